// One table per options struct drives JSON parsing, validation, --set overrides, --print-config and
// the generated reference (docs/config.md). design/ARCHITECTURE.md "Conventions" (Mitsuba-style
// strictness: every key read is known, every unknown key is an error with a "did you mean" hint).
//
// A stage adapter in pipeline/ declares its table next to the adapter, e.g.
//   const OptionTable<stages::LoadOptions>& load_options_table() {
//     static const auto table = OptionTable<stages::LoadOptions>("load")
//         .boolean("allow_multiple_components", &stages::LoadOptions::allow_multiple_components, "...")
//         .number("degenerate_area_relative", &stages::LoadOptions::degenerate_area_relative, "...",
//                 Range::between(0.0, 1e-2));
//     return table;
//   }
// Defaults come from the struct's own member initializers (read from a default-constructed T).
#pragma once
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <array>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/error.h"
#include "pipeline/json_util.h"

namespace rsp::pipeline {

enum class OptionKind { boolean, integer, number, string, path, enumeration, integer_pairs };
const char* option_kind_name(OptionKind kind);  // "boolean", "integer", ...
std::string format_number(double v);             // "1", "0.01", "1e-12" (integral values without ".0")

struct Range {
  std::optional<double> min, max;
  bool min_exclusive = false, max_exclusive = false;

  static Range any() { return {}; }
  static Range at_least(double lo) { return {lo, std::nullopt, false, false}; }
  static Range greater_than(double lo) { return {lo, std::nullopt, true, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  bool contains(double x) const;
  std::string describe() const;  // "[0, 0.01]", "> 0", ">= 1"
};

struct OptionSpec {
  std::string key;
  OptionKind kind = OptionKind::number;
  std::string doc;
  Json default_value;                // null for "no default" (only in hand-built schemas)
  Range range;                       // integer / number
  std::vector<std::string> choices;  // enumeration
};

// Type-erased table: validation, override typing, documentation.
class OptionSchema {
 public:
  explicit OptionSchema(std::string name) : name_(std::move(name)) {}
  virtual ~OptionSchema() = default;

  const std::string& name() const { return name_; }
  const std::vector<OptionSpec>& specs() const { return specs_; }
  const OptionSpec* find(const std::string& key) const;
  std::vector<std::string> keys() const;

  // Validates `in` (an object; `path` is its JSON path, e.g. "stages.load") and returns a new object
  // holding every key, with defaults filled in and paths made absolute against `base_dir`.
  // Throws Error(bad_config) "<path>.<key>: ..." for unknown keys (with a suggestion), wrong types,
  // out-of-range values and bad enum strings.
  Json resolve(const Json& in, const std::string& path, const std::string& base_dir,
               bool fill_defaults = true) const;
  // Every key with its default value.
  Json defaults() const;

  // Checks one value against its spec; returns the normalized value (integral floats -> integers,
  // relative paths -> absolute). Throws Error(bad_config) naming `path`.
  static Json check_value(const OptionSpec& spec, const Json& value, const std::string& path,
                          const std::string& base_dir);
  // Parses the text of a --set override into a JSON value of the spec's type.
  static Json parse_override_text(const OptionSpec& spec, const std::string& text,
                                  const std::string& path);

  void add_spec(OptionSpec spec);  // for hand-built schemas (top-level config sections)

 protected:
  std::string name_;
  std::vector<OptionSpec> specs_;
};

template <class T>
class OptionTable : public OptionSchema {
 public:
  explicit OptionTable(std::string name) : OptionSchema(std::move(name)) {}

  OptionTable& boolean(const char* key, bool T::*field, const char* doc) {
    return add(key, OptionKind::boolean, doc, Range::any(), {},
               [field](T& t, const Json& j) { t.*field = j.get<bool>(); },
               [field](const T& t) { return Json(t.*field); });
  }
  template <class I>
  OptionTable& integer(const char* key, I T::*field, const char* doc, Range range = Range::any()) {
    static_assert(std::is_integral_v<I>, "integer option needs an integral field");
    return add(key, OptionKind::integer, doc, range, {},
               [field](T& t, const Json& j) { t.*field = static_cast<I>(j.get<std::int64_t>()); },
               [field](const T& t) { return Json(static_cast<std::int64_t>(t.*field)); });
  }
  OptionTable& number(const char* key, double T::*field, const char* doc, Range range = Range::any()) {
    return add(key, OptionKind::number, doc, range, {},
               [field](T& t, const Json& j) { t.*field = j.get<double>(); },
               [field](const T& t) { return Json(t.*field); });
  }
  OptionTable& string(const char* key, std::string T::*field, const char* doc) {
    return add(key, OptionKind::string, doc, Range::any(), {},
               [field](T& t, const Json& j) { t.*field = j.get<std::string>(); },
               [field](const T& t) { return Json(t.*field); });
  }
  // A filesystem path; relative values are resolved against the config file's directory. If the
  // struct's default is "", the empty string is accepted and means "no file".
  OptionTable& path(const char* key, std::string T::*field, const char* doc) {
    return add(key, OptionKind::path, doc, Range::any(), {},
               [field](T& t, const Json& j) { t.*field = j.get<std::string>(); },
               [field](const T& t) { return Json(t.*field); });
  }
  // A list of integer pairs, e.g. vertex-id pairs: [[0, 1], [1, 2]] in JSON. `range` bounds every
  // number (at most 32-bit integers).
  OptionTable& integer_pairs(const char* key, std::vector<std::array<int, 2>> T::*field, const char* doc,
                             Range range = Range::any()) {
    return add(key, OptionKind::integer_pairs, doc, range, {},
               [field](T& t, const Json& j) {
                 (t.*field).clear();
                 for (const auto& p : j) (t.*field).push_back({p[0].get<int>(), p[1].get<int>()});
               },
               [field](const T& t) {
                 Json a = Json::array();
                 for (const auto& p : t.*field) a.push_back(Json::array({p[0], p[1]}));
                 return a;
               });
  }
  // Enum stored in the struct, spelled by `choices` in JSON. An unknown string is an error.
  template <class E>
  OptionTable& enumeration(const char* key, E T::*field, std::vector<std::pair<std::string, E>> choices,
                           const char* doc) {
    std::vector<std::string> names;
    for (const auto& c : choices) names.push_back(c.first);
    return add(
        key, OptionKind::enumeration, doc, Range::any(), names,
        [field, choices](T& t, const Json& j) {
          for (const auto& c : choices) {
            if (c.first == j.get<std::string>()) {
              t.*field = c.second;
              return;
            }
          }
          RSP_ASSERT(false, "enum value not validated: " << j.dump());
        },
        [field, choices](const T& t) {
          for (const auto& c : choices) {
            if (c.second == t.*field) return Json(c.first);
          }
          RSP_ASSERT(false, "enum value without a name in its option table");
          return Json();
        });
  }

  // Struct from a resolved object (output of resolve()); missing keys keep the struct defaults.
  T to_struct(const Json& resolved) const {
    T t{};
    for (std::size_t i = 0; i < specs_.size(); ++i) {
      auto it = resolved.find(specs_[i].key);
      if (it != resolved.end()) setters_[i](t, *it);
    }
    return t;
  }
  // Validates and converts in one step.
  T parse(const Json& in, const std::string& path, const std::string& base_dir) const {
    return to_struct(resolve(in, path, base_dir));
  }
  Json to_json(const T& t) const {
    Json j = Json::object();
    for (std::size_t i = 0; i < specs_.size(); ++i) j[specs_[i].key] = getters_[i](t);
    return j;
  }

 private:
  OptionTable& add(const char* key, OptionKind kind, const char* doc, Range range,
                   std::vector<std::string> choices, std::function<void(T&, const Json&)> set,
                   std::function<Json(const T&)> get) {
    OptionSpec spec;
    spec.key = key;
    spec.kind = kind;
    spec.doc = doc;
    spec.range = range;
    spec.choices = std::move(choices);
    spec.default_value = get(T{});
    add_spec(std::move(spec));
    setters_.push_back(std::move(set));
    getters_.push_back(std::move(get));
    return *this;
  }
  std::vector<std::function<void(T&, const Json&)>> setters_;
  std::vector<std::function<Json(const T&)>> getters_;
};

}  // namespace rsp::pipeline
