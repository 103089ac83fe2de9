// Strict JSON helpers for the pipeline: parsing with line/column errors and duplicate-key detection,
// short type descriptions for error messages, file reading/writing.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace rsp::pipeline {

using Json = nlohmann::json;  // std::map-backed: keys are sorted, so dump() is canonical

// Parses `text`; throws Error(bad_config) "<source>:<line>:<column>: malformed JSON: ..." on syntax
// errors and "<source>: <path>: duplicate key" when an object repeats a key.
Json parse_json_strict(const std::string& text, const std::string& source);

// "number 1.5", "string \"abc\"", "boolean true", "object", "array", "null" (values cut to 40 chars).
std::string describe_json_value(const Json& value);

// Canonical serialization used for hashing: sorted keys, no whitespace, shortest round-trip doubles.
std::string canonical_dump(const Json& value);

// Reads a whole file; throws Error(code_if_missing) if it cannot be opened.
std::string read_text_file(const std::string& path, int code_if_missing);
// Writes `text` to `path` via a temporary file renamed into place; throws Error(io).
void write_text_file_atomic(const std::string& path, const std::string& text);

}  // namespace rsp::pipeline
