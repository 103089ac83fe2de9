// "Did you mean" suggestions for misspelled keys (Levenshtein distance).
#pragma once
#include <string>
#include <vector>

namespace rsp::pipeline {

// Edit distance (insertions, deletions, substitutions; Wagner–Fischer).
int levenshtein(const std::string& a, const std::string& b);

// Closest candidate if it is close enough to be a plausible typo (distance <= max(2, |word|/3)),
// otherwise "". Ties go to the first candidate.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

// "unknown key 'x' (did you mean 'y'?)" or "unknown key 'x' (valid keys: a, b, c)".
std::string unknown_key_hint(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace rsp::pipeline
