#include "pipeline/config.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/error.h"
#include "pipeline/suggest.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {

const std::vector<std::string> kTopKeys = {"version", "input", "output", "target", "cache", "stages"};

OptionSpec make_spec(const char* key, OptionKind kind, const char* doc, Json def, Range range = {}) {
  OptionSpec s;
  s.key = key;
  s.kind = kind;
  s.doc = doc;
  s.default_value = std::move(def);
  s.range = range;
  return s;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string absolute_from_cwd(const std::string& p) {
  return fs::absolute(fs::path(p)).lexically_normal().string();
}

}  // namespace

const OptionSchema& top_level_schema() {
  static const OptionSchema schema = [] {
    OptionSchema s("config");
    s.add_spec(make_spec("version", OptionKind::integer, "Config format version; must be 1.", Json(),
                         Range::between(1, 1)));
    s.add_spec(make_spec("input", OptionKind::path,
                         "Input triangle mesh (OBJ, OFF, PLY, STL). Required to run (or --input).", Json()));
    s.add_spec(make_spec("output", OptionKind::path,
                         "Output mesh, .obj or .ply, written in the input's units. Required to run (or --output).",
                         Json()));
    return s;
  }();
  return schema;
}

const OptionSchema& target_schema() {
  static const OptionSchema schema = [] {
    OptionSchema s("target");
    s.add_spec(make_spec("faces", OptionKind::integer, "Target number of output quads.", Json(),
                         Range::at_least(1)));
    s.add_spec(make_spec("edge_length", OptionKind::number,
                         "Target quad edge length in the input's units.", Json(), Range::greater_than(0)));
    return s;
  }();
  return schema;
}

const OptionSchema& cache_schema() {
  static const OptionSchema schema = [] {
    OptionSchema s("cache");
    s.add_spec(make_spec("dir", OptionKind::path, "Artifact cache directory.", Json(".rsp-cache")));
    s.add_spec(make_spec("enabled", OptionKind::boolean,
                         "Read and write cached artifacts (--no-cache turns it off).", Json(true)));
    return s;
  }();
  return schema;
}

Json TargetSpec::to_json() const {
  return kind == Kind::faces ? Json{{"faces", faces}} : Json{{"edge_length", edge_length}};
}

const Json& Config::stage_options(const std::string& stage) const {
  auto it = stages.find(stage);
  RSP_ASSERT(it != stages.end(), "no options for stage " << stage);
  return *it;
}

Json Config::to_json() const {
  Json j = Json::object();
  j["version"] = version;
  if (!input.empty()) j["input"] = input;
  if (!output.empty()) j["output"] = output;
  j["target"] = target.to_json();
  j["cache"] = {{"dir", cache.dir}, {"enabled", cache.enabled}};
  j["stages"] = stages;
  return j;
}

Json builtin_default_json(const StageRegistry& registry) {
  Json j = Json::object();
  j["version"] = kConfigVersion;
  j["target"] = TargetSpec{}.to_json();
  j["cache"] = cache_schema().defaults();
  Json stages = Json::object();
  for (const auto& s : registry.stages()) stages[s.name] = s.options->defaults();
  j["stages"] = stages;
  return j;
}

void apply_set_override(Json& raw, const std::string& assignment, const StageRegistry& registry) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error(ErrorCode::usage, "--set expects KEY=VALUE (e.g. stages.load.allow_multiple_components=true), got '" +
                                      assignment + "'");
  }
  std::string key = assignment.substr(0, eq);
  std::string text = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  auto fail = [&](const std::string& what) { throw Error(ErrorCode::bad_config, "--set " + assignment + ": " + what); };
  auto leaf = [&](const OptionSchema& schema, std::size_t i, const std::string& prefix) -> const OptionSpec& {
    if (parts.size() != i + 1) {
      if (parts.size() <= i) fail(prefix + " is an object; name one of its keys");
      fail(prefix + "." + parts[i] + " is not an object");
    }
    const OptionSpec* spec = schema.find(parts[i]);
    if (!spec) fail(prefix + "." + parts[i] + ": " + unknown_key_hint(parts[i], schema.keys()));
    return *spec;
  };
  auto ensure_object = [](Json& j) -> Json& {
    if (!j.is_object()) j = Json::object();
    return j;
  };
  const std::string& head = parts[0];
  if (head == "version" || head == "input" || head == "output") {
    if (parts.size() != 1) fail(head + " is not an object");
    const OptionSpec* spec = top_level_schema().find(head);
    Json v = OptionSchema::parse_override_text(*spec, text, key);
    if (spec->kind == OptionKind::path) v = absolute_from_cwd(text);
    ensure_object(raw)[head] = v;
  } else if (head == "target") {
    const OptionSpec& spec = leaf(target_schema(), 1, "target");
    // A target is exactly one of faces / edge_length: setting one replaces the other.
    ensure_object(raw)["target"] = Json{{spec.key, OptionSchema::parse_override_text(spec, text, key)}};
  } else if (head == "cache") {
    const OptionSpec& spec = leaf(cache_schema(), 1, "cache");
    Json v = OptionSchema::parse_override_text(spec, text, key);
    if (spec.kind == OptionKind::path) v = absolute_from_cwd(text);
    ensure_object(ensure_object(raw)["cache"])[spec.key] = v;
  } else if (head == "stages") {
    if (parts.size() < 2) fail("stages is an object; name a stage and an option");
    const StageDef* stage = registry.find_stage(parts[1]);
    if (!stage) fail("stages." + parts[1] + ": unknown stage '" + parts[1] + "'" +
                     [&] {
                       std::string best = closest_match(parts[1], registry.stage_names());
                       return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
                     }());
    const OptionSpec& spec = leaf(*stage->options, 2, "stages." + parts[1]);
    Json v = OptionSchema::parse_override_text(spec, text, key);
    if (spec.kind == OptionKind::path) v = absolute_from_cwd(text);
    ensure_object(ensure_object(ensure_object(raw)["stages"])[parts[1]])[spec.key] = v;
  } else {
    fail(unknown_key_hint(head, kTopKeys));
  }
}

Config resolve_config(Json raw, const std::string& base_dir, const std::string& source,
                      const StageRegistry& registry, const ConfigOverrides& overrides) {
  for (const auto& s : overrides.set) apply_set_override(raw, s, registry);
  if (!raw.is_object()) {
    throw Error(ErrorCode::bad_config, source + ": expected a JSON object at the top level, got " +
                                           describe_json_value(raw));
  }
  if (overrides.input) raw["input"] = absolute_from_cwd(*overrides.input);
  if (overrides.output) raw["output"] = absolute_from_cwd(*overrides.output);
  if (overrides.cache_dir) {
    if (!raw["cache"].is_object()) raw["cache"] = Json::object();
    raw["cache"]["dir"] = absolute_from_cwd(*overrides.cache_dir);
  }
  if (overrides.no_cache) {
    if (!raw["cache"].is_object()) raw["cache"] = Json::object();
    raw["cache"]["enabled"] = false;
  }

  Config cfg;
  cfg.source = source;
  cfg.base_dir = base_dir;
  try {
    for (auto it = raw.begin(); it != raw.end(); ++it) {
      if (std::find(kTopKeys.begin(), kTopKeys.end(), it.key()) == kTopKeys.end()) {
        throw Error(ErrorCode::bad_config, it.key() + ": " + unknown_key_hint(it.key(), kTopKeys));
      }
    }
    // version, input, output
    Json top = Json::object();
    for (const char* k : {"version", "input", "output"}) {
      if (raw.contains(k)) top[k] = raw[k];
    }
    if (!raw.contains("version")) {
      throw Error(ErrorCode::bad_config, "version: missing (add \"version\": 1)");
    }
    if (raw["version"].is_number_integer() && raw["version"].get<std::int64_t>() != kConfigVersion) {
      throw Error(ErrorCode::bad_config, "version: unsupported config version " + raw["version"].dump() +
                                             " (this build reads version 1)");
    }
    Json t = top_level_schema().resolve(top, "", base_dir, false);
    // resolve() names keys ".key" for an empty path; keep messages clean by re-checking here.
    cfg.version = int(t["version"].get<std::int64_t>());
    if (t.contains("input")) cfg.input = t["input"].get<std::string>();
    if (t.contains("output")) {
      cfg.output = t["output"].get<std::string>();
      std::string ext = lower(fs::path(cfg.output).extension().string());
      if (ext != ".obj" && ext != ".ply") {
        throw Error(ErrorCode::bad_config, "output: unsupported extension '" +
                                               fs::path(cfg.output).extension().string() +
                                               "' (use .obj or .ply)");
      }
    }
    // target
    if (raw.contains("target")) {
      Json tj = target_schema().resolve(raw["target"], "target", base_dir, false);
      bool has_faces = tj.contains("faces"), has_length = tj.contains("edge_length");
      if (has_faces == has_length) {
        throw Error(ErrorCode::bad_config, has_faces ? "target: give either 'faces' or 'edge_length', not both"
                                                     : "target: exactly one of 'faces' or 'edge_length' is required");
      }
      if (has_faces) {
        cfg.target.kind = TargetSpec::Kind::faces;
        cfg.target.faces = tj["faces"].get<std::int64_t>();
      } else {
        cfg.target.kind = TargetSpec::Kind::edge_length;
        cfg.target.edge_length = tj["edge_length"].get<double>();
      }
    }
    // cache
    Json cj = cache_schema().resolve(raw.contains("cache") ? raw["cache"] : Json::object(), "cache", base_dir);
    cfg.cache.dir = cj["dir"].get<std::string>();
    cfg.cache.enabled = cj["enabled"].get<bool>();
    // stages
    Json sj = raw.contains("stages") ? raw["stages"] : Json::object();
    if (!sj.is_object()) {
      throw Error(ErrorCode::bad_config, "stages: expected an object, got " + describe_json_value(sj));
    }
    for (auto it = sj.begin(); it != sj.end(); ++it) {
      if (!registry.find_stage(it.key())) {
        std::string best = closest_match(it.key(), registry.stage_names());
        std::string msg = "stages." + it.key() + ": unknown stage '" + it.key() + "'";
        if (!best.empty()) {
          msg += " (did you mean '" + best + "'?)";
        } else {
          msg += " (stages in this build: ";
          auto names = registry.stage_names();
          for (std::size_t i = 0; i < names.size(); ++i) msg += (i ? ", " : "") + names[i];
          msg += ")";
        }
        throw Error(ErrorCode::bad_config, msg);
      }
    }
    for (const auto& stage : registry.stages()) {
      Json in = sj.contains(stage.name) ? sj[stage.name] : Json::object();
      cfg.stages[stage.name] = stage.options->resolve(in, "stages." + stage.name, base_dir);
    }
  } catch (const Error& e) {
    if (e.code() != ErrorCode::bad_config) throw;
    std::string msg = e.what();
    if (!msg.empty() && msg[0] == '.') msg = msg.substr(1);  // top-level keys: ".input" -> "input"
    throw Error(ErrorCode::bad_config, source + ": " + msg);
  }
  return cfg;
}

Config load_config(const std::string& path, const StageRegistry& registry, const ConfigOverrides& overrides) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCode::missing_input, "config file not found: " + path);
  if (fs::is_directory(path, ec)) throw Error(ErrorCode::usage, "config path is a directory: " + path);
  std::string text = read_text_file(path, int(ErrorCode::missing_input));
  Json raw = parse_json_strict(text, path);
  std::string base_dir = fs::absolute(fs::path(path)).parent_path().lexically_normal().string();
  return resolve_config(std::move(raw), base_dir, path, registry, overrides);
}

Config builtin_default_config(const StageRegistry& registry, const ConfigOverrides& overrides) {
  return resolve_config(builtin_default_json(registry), fs::current_path().string(), "<built-in default config>",
                        registry, overrides);
}

}  // namespace rsp::pipeline
