#include "pipeline/json_util.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {

// Line and column (1-based) of byte offset `byte` (nlohmann reports the offset one past the error).
void line_column(const std::string& text, std::size_t byte, std::size_t& line, std::size_t& column) {
  line = 1;
  column = 1;
  std::size_t end = std::min(byte > 0 ? byte - 1 : 0, text.size());
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
}

std::string join_path(const std::vector<std::string>& parts) {
  std::string s;
  for (const auto& p : parts) {
    if (!s.empty() && p.front() != '[') s += '.';
    s += p;
  }
  return s;
}

}  // namespace

Json parse_json_strict(const std::string& text, const std::string& source) {
  // Track keys per open object to reject duplicates (nlohmann keeps the last one silently).
  struct Frame {
    bool is_object;
    std::set<std::string> keys;
    std::string name;  // key under which this container sits
    int index = 0;     // next array index
  };
  std::vector<Frame> stack;
  std::string pending_key;
  std::string duplicate_path;
  auto path_of = [&](const std::string& leaf) {
    std::vector<std::string> parts;
    for (std::size_t i = 1; i < stack.size(); ++i) parts.push_back(stack[i].name);
    if (!leaf.empty()) parts.push_back(leaf);
    return join_path(parts);
  };
  auto callback = [&](int /*depth*/, Json::parse_event_t event, Json& parsed) -> bool {
    switch (event) {
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start: {
        std::string name = pending_key;
        if (!stack.empty() && !stack.back().is_object) name = "[" + std::to_string(stack.back().index) + "]";
        stack.push_back({event == Json::parse_event_t::object_start, {}, name, 0});
        pending_key.clear();
        break;
      }
      case Json::parse_event_t::key: {
        std::string key = parsed.get<std::string>();
        if (!stack.back().keys.insert(key).second && duplicate_path.empty()) duplicate_path = path_of(key);
        pending_key = key;
        break;
      }
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        stack.pop_back();
        if (!stack.empty() && !stack.back().is_object) ++stack.back().index;
        break;
      case Json::parse_event_t::value:
        if (!stack.empty() && !stack.back().is_object) ++stack.back().index;
        pending_key.clear();
        break;
    }
    return true;
  };
  Json result;
  try {
    result = Json::parse(text, callback, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const Json::parse_error& e) {
    std::size_t line, column;
    line_column(text, e.byte, line, column);
    std::string what = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] parse error at line 1, column 2: " prefix.
    auto colon = what.find(": ");
    std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    throw Error(ErrorCode::bad_config, source + ":" + std::to_string(line) + ":" +
                                           std::to_string(column) + ": malformed JSON: " + detail);
  }
  if (!duplicate_path.empty()) {
    throw Error(ErrorCode::bad_config, source + ": " + duplicate_path + ": duplicate key");
  }
  return result;
}

std::string describe_json_value(const Json& value) {
  auto cut = [](std::string s) { return s.size() > 40 ? s.substr(0, 37) + "..." : s; };
  switch (value.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return std::string("boolean ") + (value.get<bool>() ? "true" : "false");
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "number " + value.dump();
    case Json::value_t::string: return "string " + cut(value.dump());
    case Json::value_t::object: return "object";
    case Json::value_t::array: return "array";
    default: return "value";
  }
}

std::string canonical_dump(const Json& value) { return value.dump(); }

std::string read_text_file(const std::string& path, int code_if_missing) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(static_cast<ErrorCode>(code_if_missing),
                "cannot open " + path + (fs::exists(path) ? " (unreadable)" : " (no such file)"));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text_file_atomic(const std::string& path, const std::string& text) {
  std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(ErrorCode::io, "cannot write " + path);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(ErrorCode::io, "write failed: " + path);
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(ErrorCode::io, "cannot write " + path + ": rename failed");
  }
}

}  // namespace rsp::pipeline
