#include "pipeline/option_table.h"

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "pipeline/suggest.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

const char* option_kind_name(OptionKind kind) {
  switch (kind) {
    case OptionKind::boolean: return "boolean";
    case OptionKind::integer: return "integer";
    case OptionKind::number: return "number";
    case OptionKind::string: return "string";
    case OptionKind::path: return "path";
    case OptionKind::enumeration: return "enum";
    case OptionKind::integer_pairs: return "integer pairs";
  }
  return "value";
}

bool Range::contains(double x) const {
  if (min && (min_exclusive ? !(x > *min) : !(x >= *min))) return false;
  if (max && (max_exclusive ? !(x < *max) : !(x <= *max))) return false;
  return true;
}

std::string format_number(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  return Json(v).dump();
}

std::string Range::describe() const {
  auto num = [](double v) { return format_number(v); };
  if (min && max) {
    return std::string(min_exclusive ? "(" : "[") + num(*min) + ", " + num(*max) + (max_exclusive ? ")" : "]");
  }
  if (min) return std::string(min_exclusive ? "> " : ">= ") + num(*min);
  if (max) return std::string(max_exclusive ? "< " : "<= ") + num(*max);
  return "any";
}

const OptionSpec* OptionSchema::find(const std::string& key) const {
  for (const auto& s : specs_) {
    if (s.key == key) return &s;
  }
  return nullptr;
}

std::vector<std::string> OptionSchema::keys() const {
  std::vector<std::string> k;
  for (const auto& s : specs_) k.push_back(s.key);
  return k;
}

void OptionSchema::add_spec(OptionSpec spec) {
  RSP_ASSERT(find(spec.key) == nullptr, "duplicate option '" << spec.key << "' in table " << name_);
  specs_.push_back(std::move(spec));
}

Json OptionSchema::defaults() const {
  Json j = Json::object();
  for (const auto& s : specs_) {
    if (!s.default_value.is_null()) j[s.key] = s.default_value;
  }
  return j;
}

Json OptionSchema::check_value(const OptionSpec& spec, const Json& value, const std::string& path,
                               const std::string& base_dir) {
  auto fail = [&](const std::string& what) { throw Error(ErrorCode::bad_config, path + ": " + what); };
  auto expected = [&](const char* type) {
    fail(std::string("expected ") + type + ", got " + describe_json_value(value));
  };
  switch (spec.kind) {
    case OptionKind::boolean:
      if (!value.is_boolean()) expected("a boolean (true or false)");
      return value;
    case OptionKind::integer: {
      if (!value.is_number()) expected("an integer");
      Json out;
      if (value.is_number_float()) {
        double d = value.get<double>();
        if (d != std::floor(d) || std::abs(d) > 9.0e15) expected("an integer");
        out = static_cast<std::int64_t>(d);
      } else if (value.is_number_unsigned() && value.get<std::uint64_t>() > std::uint64_t(INT64_MAX)) {
        fail("value " + value.dump() + " is too large");
      } else {
        out = value.get<std::int64_t>();
      }
      if (!spec.range.contains(double(out.get<std::int64_t>()))) {
        fail("value " + out.dump() + " is out of range (must be " + spec.range.describe() + ")");
      }
      return out;
    }
    case OptionKind::number: {
      if (!value.is_number()) expected("a number");
      double d = value.get<double>();
      if (!std::isfinite(d)) fail("value must be finite");
      if (!spec.range.contains(d)) {
        fail("value " + format_number(d) + " is out of range (must be " + spec.range.describe() + ")");
      }
      return Json(d);
    }
    case OptionKind::string:
      if (!value.is_string()) expected("a string");
      return value;
    case OptionKind::path: {
      if (!value.is_string()) expected("a path string");
      std::string p = value.get<std::string>();
      if (p.empty()) {
        if (spec.default_value == Json("")) return Json("");  // optional path: "" means no file
        fail("path must not be empty");
      }
      fs::path fp(p);
      if (fp.is_relative() && !base_dir.empty()) fp = fs::path(base_dir) / fp;
      return Json(fp.lexically_normal().string());
    }
    case OptionKind::integer_pairs: {
      if (!value.is_array()) expected("an array of [a, b] integer pairs");
      Json out = Json::array();
      for (std::size_t i = 0; i < value.size(); ++i) {
        const Json& p = value[i];
        const std::string at = path + "[" + std::to_string(i) + "]";
        if (!p.is_array() || p.size() != 2) {
          throw Error(ErrorCode::bad_config, at + ": expected a pair [a, b], got " + describe_json_value(p));
        }
        Json pair = Json::array();
        for (const Json& x : p) {
          // Integers, or integral floats (as for integer options), within 32 bits.
          const double d = x.is_number() ? x.get<double>() : 0.5;
          if (!x.is_number() || d != std::floor(d) || d < double(INT32_MIN) || d > double(INT32_MAX)) {
            throw Error(ErrorCode::bad_config, at + ": expected 32-bit integers, got " + describe_json_value(x));
          }
          const auto v = static_cast<std::int64_t>(d);
          if (!spec.range.contains(double(v))) {
            throw Error(ErrorCode::bad_config, at + ": value " + std::to_string(v) + " is out of range (must be " +
                                                   spec.range.describe() + ")");
          }
          pair.push_back(v);
        }
        out.push_back(pair);
      }
      return out;
    }
    case OptionKind::enumeration: {
      if (!value.is_string()) expected("a string");
      std::string s = value.get<std::string>();
      for (const auto& c : spec.choices) {
        if (c == s) return value;
      }
      std::string msg = "invalid value \"" + s + "\" (choices: ";
      for (std::size_t i = 0; i < spec.choices.size(); ++i) msg += (i ? ", " : "") + spec.choices[i];
      msg += ")";
      std::string best = closest_match(s, spec.choices);
      if (!best.empty()) msg += "; did you mean \"" + best + "\"?";
      fail(msg);
    }
  }
  return value;
}

Json OptionSchema::resolve(const Json& in, const std::string& path, const std::string& base_dir,
                           bool fill_defaults) const {
  if (!in.is_object()) {
    throw Error(ErrorCode::bad_config, path + ": expected an object, got " + describe_json_value(in));
  }
  for (auto it = in.begin(); it != in.end(); ++it) {
    if (!find(it.key())) {
      throw Error(ErrorCode::bad_config, path + "." + it.key() + ": " + unknown_key_hint(it.key(), keys()));
    }
  }
  Json out = Json::object();
  for (const auto& spec : specs_) {
    auto it = in.find(spec.key);
    if (it != in.end()) {
      out[spec.key] = check_value(spec, *it, path + "." + spec.key, base_dir);
    } else if (fill_defaults && !spec.default_value.is_null()) {
      out[spec.key] = spec.kind == OptionKind::path
                          ? check_value(spec, spec.default_value, path + "." + spec.key, base_dir)
                          : spec.default_value;
    }
  }
  return out;
}

Json OptionSchema::parse_override_text(const OptionSpec& spec, const std::string& text,
                                       const std::string& path) {
  auto fail = [&](const char* type) {
    throw Error(ErrorCode::bad_config,
                "--set " + path + "=" + text + ": expected " + type + " for " + path);
  };
  switch (spec.kind) {
    case OptionKind::boolean:
      if (text == "true") return Json(true);
      if (text == "false") return Json(false);
      fail("true or false");
      break;
    case OptionKind::integer: {
      errno = 0;
      char* end = nullptr;
      long long v = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno == ERANGE) {
        // Accept integral numbers in exponent form ("1e4").
        double d = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || d != std::floor(d) || std::abs(d) > 9.0e15) fail("an integer");
        return Json(static_cast<std::int64_t>(d));
      }
      return Json(static_cast<std::int64_t>(v));
    }
    case OptionKind::number: {
      char* end = nullptr;
      double d = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(d)) fail("a number");
      return Json(d);
    }
    case OptionKind::integer_pairs: {
      Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded()) fail("a JSON array of [a, b] integer pairs, e.g. [[0,1],[1,2]]");
      return j;  // shape checked by check_value
    }
    case OptionKind::string:
    case OptionKind::path:
    case OptionKind::enumeration: return Json(text);
  }
  return Json(text);
}

}  // namespace rsp::pipeline
