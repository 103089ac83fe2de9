// Runs the registered stages in order with the artifact cache (design/ARCHITECTURE.md "What flows
// through the pipeline"). A stage's cache key hashes its name, version, artifact format, canonical
// options, external inputs (e.g. the input file's SHA-256) and the keys of its input artifacts, so
// changing one stage's options re-runs that stage and the stages after it only.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "pipeline/config.h"
#include "pipeline/registry.h"

namespace rsp::pipeline {

struct RunOptions {
  std::vector<std::string> force;  // stages recomputed even when cached; "all" forces every stage
  std::string until;               // last stage to run (empty: the whole pipeline)
};

struct StageRecord {
  std::string stage;
  std::string key;          // cache key (64 hex characters)
  bool cached = false;      // true: valid entry found, nothing computed
  double seconds = 0.0;     // compute time, or cache check time when cached
  double failed_attempt_seconds = 0.0;  // compute time of a failed first attempt (rsp.retry_with_sliver_flips), not in seconds
  std::string cache_dir;    // entry directory; empty when the cache is disabled or unwritable
  std::string note;         // e.g. "corrupt cache entry (file mesh.bin does not match its SHA-256); recomputed"
  Json summary;             // facts reported by the stage (counts, area, warnings)
  int component = -1;       // >= 0: the record of one connected component's run (see components.h)
  int num_components = 0;   // with component >= 0: how many components the mesh has
};

// One connected component's run when the loaded mesh has several (pipeline/components.h).
struct ComponentRecord {
  int index = 0;
  int faces = 0;                 // input triangles of the component
  double area = 0.0;             // user units
  double area_share = 0.0;
  double expected_quads = 0.0;   // area / target edge length^2
  Json target;                   // the component's target (faces split by area share)
  std::string status;            // "remeshed", "kept" or "dropped" (too small for one quad), "stopped" (--until),
                                 // "failed_kept" (a stage failed, load.failed_components = keep)
  Json error;                    // with "failed_kept": stage, error, message
  std::vector<StageRecord> stages;  // the stages after load
};

struct RunResult {
  std::vector<StageRecord> stages;
  std::string last_stage;
  bool output_written = false;
  std::string output_path;
  std::string output_stage;  // the stage whose artifact was written as the output
  std::vector<ComponentRecord> components;  // empty unless the loaded mesh has several components
  Json merged_metrics;       // per-component and total metrics of a merged output (else null)
};

// A stage failed; code() is the stage's error code (bad_input_data, missing_input, stage_failed ...).
class StageError : public core::Error {
 public:
  StageError(std::string stage, core::ErrorCode code, const std::string& message)
      : core::Error(code, message), stage_(std::move(stage)) {}
  const std::string& stage() const { return stage_; }

 private:
  std::string stage_;
};

// Cache key of one stage (exposed for tests and tools).
std::string stage_cache_key(const StageDef& stage, const ArtifactCodec& codec, const Json& options,
                            const Json& external, const Json& input_keys);

// Throws Error(usage) if --until / --force name an unknown stage (with a suggestion).
void validate_run_options(const StageRegistry& registry, const RunOptions& options);

// Runs the pipeline up to options.until. When the first stage is `load` and its mesh has several
// connected components, the later stages run once per component (own cache keys, target split by
// area share) and the output is merged (pipeline/components.h); result.stages then holds the load
// record and, per later stage, a record summing the components' times. writes config.output when the last stage of the pipeline
// ran and config.output is set. The output is the artifact of the last stage whose codec has
// write_output (a cross field is not a mesh: the refined mesh of `features` is written until a
// later stage produces one). `on_stage` is called after each stage with its record.
// Throws StageError for a failing stage, Error(io) for an unwritable output, Error(usage) for an
// unknown --until / --force stage.
RunResult run_pipeline(const Config& config, const StageRegistry& registry, const RunOptions& options,
                       const std::function<void(const StageRecord&)>& on_stage = {});

}  // namespace rsp::pipeline
