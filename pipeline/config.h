// Strict JSON configuration of an rsp-remesh run (docs/config.md is generated from the same tables):
//   { "version": 1, "input": "mesh.obj", "output": "out.obj",
//     "target": {"faces": 3000} | {"edge_length": 0.05},
//     "cache": {"dir": ".rsp-cache", "enabled": true},
//     "stages": { "load": {...}, ... } }
// Relative paths are resolved against the config file's directory (command-line paths against the
// current directory). Every error is Error(bad_config) naming the source and the JSON path.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/json_util.h"
#include "pipeline/option_table.h"
#include "pipeline/registry.h"

namespace rsp::pipeline {

constexpr int kConfigVersion = 1;

struct TargetSpec {
  enum class Kind { faces, edge_length };
  Kind kind = Kind::faces;
  std::int64_t faces = 3000;  // number of output quads (Kind::faces)
  double edge_length = 0.0;   // quad edge length in the input's units (Kind::edge_length)
  Json to_json() const;
};

struct CacheSettings {
  std::string dir;            // absolute
  bool enabled = true;
};

struct Config {
  int version = kConfigVersion;
  std::string source;         // config file path, or "<built-in default>"
  std::string base_dir;       // directory relative paths were resolved against (absolute)
  std::string input;          // absolute; empty if not set
  std::string output;         // absolute; empty if not set
  TargetSpec target;
  CacheSettings cache;
  Json stages = Json::object();  // stage name -> resolved options (every registered stage present)

  const Json& stage_options(const std::string& stage) const;
  Json to_json() const;       // fully resolved (what --print-config prints; loadable as a config)
};

// Command-line additions; paths relative to the current directory.
struct ConfigOverrides {
  std::vector<std::string> set;           // "stages.load.degenerate_area_relative=1e-10"
  std::optional<std::string> input, output, cache_dir;
  bool no_cache = false;
};

// Schemas of the top-level sections (also used by the generated reference).
const OptionSchema& top_level_schema();  // version, input, output
const OptionSchema& target_schema();     // faces, edge_length (exactly one)
const OptionSchema& cache_schema();      // dir, enabled

// Reads and resolves a config file.
Config load_config(const std::string& path, const StageRegistry& registry,
                   const ConfigOverrides& overrides = {});
// The built-in default (same content as configs/default.json), resolved against the current directory.
Config builtin_default_config(const StageRegistry& registry, const ConfigOverrides& overrides = {});
// The JSON document of the built-in default config (no input/output).
Json builtin_default_json(const StageRegistry& registry);

// Validates a parsed document. `source` prefixes error messages.
Config resolve_config(Json raw, const std::string& base_dir, const std::string& source,
                      const StageRegistry& registry, const ConfigOverrides& overrides = {});

// Applies one "--set a.b.c=value" to a raw document, typing the value by its option table.
void apply_set_override(Json& raw, const std::string& assignment, const StageRegistry& registry);

}  // namespace rsp::pipeline
