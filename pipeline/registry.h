// Stage registry: each stage declares its name, version, options table, input artifacts (earlier
// stages) and output artifact type. The product pipeline is assembled in pipeline/product.cpp.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "pipeline/artifact.h"
#include "pipeline/json_util.h"
#include "pipeline/option_table.h"

namespace rsp::pipeline {

struct Config;

// What a stage's run function receives.
struct StageContext {
  const Config& config;
  const Json& options;               // resolved options object (every key present)
  std::vector<ArtifactPtr> inputs;   // in the order of StageDef::inputs
  Json summary = Json::object();     // small facts the stage reports (stored in the manifest, printed)
};

struct StageDef {
  std::string name;                  // "load"; also the key under "stages" in the config
  int version = 1;                   // bump when the algorithm's output changes (part of the cache key)
  const OptionSchema* options = nullptr;  // static lifetime
  std::vector<std::string> inputs;   // names of earlier stages whose artifacts this stage reads
  std::string output;                // artifact type (a registered ArtifactCodec)
  std::string doc;                   // one line for docs/config.md
  // Extra cache-key material from outside the pipeline (e.g. the input file's content hash, or the
  // target if the stage uses it). May be empty. Throws like the stage would (missing input ...).
  std::function<Json(const Config&)> external_key;
  std::function<ArtifactPtr(StageContext&)> run;
  // Optional: the stage's one-line summary for the CLI, from its summary object (may be cached).
  std::function<std::string(const Json& summary)> describe;
};

class StageRegistry {
 public:
  void add_codec(ArtifactCodec codec);
  // Checks: unique name, options table present, inputs are already registered stages, codec exists.
  void add_stage(StageDef stage);

  const std::vector<StageDef>& stages() const { return stages_; }
  const StageDef* find_stage(const std::string& name) const;
  int stage_index(const std::string& name) const;  // -1 if unknown
  std::vector<std::string> stage_names() const;
  const ArtifactCodec& codec(const std::string& type) const;

 private:
  std::vector<StageDef> stages_;
  std::vector<ArtifactCodec> codecs_;
};

}  // namespace rsp::pipeline
