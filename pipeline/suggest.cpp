#include "pipeline/suggest.h"

#include <algorithm>

namespace rsp::pipeline {

int levenshtein(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = int(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = int(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  int limit = std::max<int>(2, int(word.size()) / 3);
  std::string best;
  int best_distance = limit + 1;
  for (const auto& c : candidates) {
    int d = levenshtein(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

std::string unknown_key_hint(const std::string& word, const std::vector<std::string>& candidates) {
  std::string msg = "unknown key '" + word + "'";
  std::string best = closest_match(word, candidates);
  if (!best.empty()) return msg + " (did you mean '" + best + "'?)";
  if (candidates.empty()) return msg + " (this object takes no keys)";
  msg += " (valid keys: ";
  for (std::size_t i = 0; i < candidates.size(); ++i) msg += (i ? ", " : "") + candidates[i];
  return msg + ")";
}

}  // namespace rsp::pipeline
