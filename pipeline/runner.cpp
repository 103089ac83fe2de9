#include "pipeline/runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "core/hash.h"
#include "core/log.h"
#include "pipeline/cache.h"
#include "pipeline/components.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/mesh_artifact.h"
#include "pipeline/suggest.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {

constexpr int kCacheKeyFormat = 1;
constexpr const char* kCreatedBy = "rsp-remesh";

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void check_stage_name(const StageRegistry& registry, const std::string& name, const char* flag) {
  if (registry.find_stage(name)) return;
  std::string msg = std::string(flag) + " " + name + ": unknown stage";
  std::string best = closest_match(name, registry.stage_names());
  if (!best.empty()) msg += " (did you mean '" + best + "'?)";
  throw Error(ErrorCode::usage, msg);
}

// Fails early (before any stage runs) if the output file cannot be created.
void check_output_writable(const std::string& output) {
  fs::path out(output);
  std::error_code ec;
  if (fs::is_directory(out, ec)) throw Error(ErrorCode::io, "output " + output + " is a directory");
  fs::path parent = out.parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec || !fs::is_directory(parent)) {
      throw Error(ErrorCode::io, "cannot create output directory " + parent.string() +
                                     (ec ? ": " + ec.message() : std::string()));
    }
  }
  fs::path probe = parent / (".rsp-write-test-" + std::to_string(::getpid()));
  std::ofstream f(probe);
  if (!f) throw Error(ErrorCode::io, "cannot write to output directory " + parent.string());
  f.close();
  fs::remove(probe, ec);
}

}  // namespace

void validate_run_options(const StageRegistry& registry, const RunOptions& options) {
  if (!options.until.empty()) check_stage_name(registry, options.until, "--until");
  for (const auto& f : options.force) {
    if (f != "all") check_stage_name(registry, f, "--force");
  }
}

std::string stage_cache_key(const StageDef& stage, const ArtifactCodec& codec, const Json& options,
                            const Json& external, const Json& input_keys) {
  Json material = {{"cache_key_format", kCacheKeyFormat},
                   {"stage", stage.name},
                   {"stage_version", stage.version},
                   {"artifact", codec.type},
                   {"artifact_version", codec.version},
                   {"options", options},
                   {"external", external},
                   {"inputs", input_keys}};
  return core::sha256_hex(canonical_dump(material));
}

namespace {

StageError stage_error_of(const StageDef& s, const std::exception& e, const std::string& context) {
  if (auto* se = dynamic_cast<const StageError*>(&e))
    return context.empty() ? *se : StageError(se->stage(), se->code(), context + se->what());
  if (auto* ce = dynamic_cast<const Error*>(&e)) return StageError(s.name, ce->code(), context + ce->what());
  return StageError(s.name, ErrorCode::internal, context + "unexpected exception: " + e.what());
}

// The stages 0..last of one run (the whole mesh, or one component seeded with its own stage-0
// artifact and key): keys, cache probes, lazy loading of cached inputs, computation and storage.
struct Chain {
  Config config;  // a copy: a retry changes stage options (run_with_retry)
  const StageRegistry& registry;
  ArtifactCache* cache;
  const std::vector<bool>& forced;
  int last;
  std::string context;  // prefix of error messages ("component 3 of 10 (120 faces): ")
  int component = -1, num_components = 0;
  std::vector<std::string> keys;
  std::vector<Json> externals, input_keys;
  std::vector<ArtifactPtr> artifacts;
  std::vector<bool> replace;
  std::vector<StageRecord> recs;
  int done = -1;  // last stage that finished

  Chain(const Config& c, const StageRegistry& r, ArtifactCache* ca, const std::vector<bool>& f, int l)
      : config(c), registry(r), cache(ca), forced(f), last(l), keys(l + 1), externals(l + 1), input_keys(l + 1),
        artifacts(l + 1), replace(l + 1, false), recs(l + 1) {}

  const StageDef& stage(int i) const { return registry.stages()[i]; }

  // Keys depend only on options, external inputs and the input stages' keys.
  void make_keys(int first) {
    for (int i = first; i <= last; ++i) {
      const StageDef& s = stage(i);
      try {
        externals[i] = s.external_key ? s.external_key(config) : Json::object();
      } catch (const std::exception& e) {
        throw stage_error_of(s, e, context);
      }
      input_keys[i] = Json::object();
      for (const auto& in : s.inputs) input_keys[i][in] = keys[registry.stage_index(in)];
      keys[i] = stage_cache_key(s, registry.codec(s.output), config.stage_options(s.name), externals[i],
                                input_keys[i]);
      recs[i].stage = s.name;
      recs[i].key = keys[i];
      recs[i].component = component;
      recs[i].num_components = num_components;
    }
  }

  void seed(int i, ArtifactPtr artifact, const std::string& key) {
    artifacts[i] = std::move(artifact);
    keys[i] = key;
    recs[i].stage = stage(i).name;
    recs[i].key = key;
  }

  void compute(int i) {
    const StageDef& s = stage(i);
    StageRecord& rec = recs[i];
    std::vector<ArtifactPtr> inputs;
    for (const auto& in : s.inputs) inputs.push_back(obtain(registry.stage_index(in)));
    StageContext ctx{config, config.stage_options(s.name), std::move(inputs)};
    auto t0 = std::chrono::steady_clock::now();
    try {
      artifacts[i] = s.run(ctx);
      RSP_ASSERT(artifacts[i] != nullptr, "stage " << s.name << " returned no artifact");
    } catch (const std::exception& e) {
      rec.seconds = seconds_since(t0);  // the failed attempt's time (run_with_retry reports it)
      throw stage_error_of(s, e, context);
    }
    rec.cached = false;
    rec.seconds = seconds_since(t0);
    rec.summary = ctx.summary;
    rec.cache_dir.clear();
    if (!cache) return;
    const ArtifactCodec& codec = registry.codec(s.output);
    Json manifest = {{"stage_version", s.version},
                     {"artifact", codec.type},
                     {"artifact_version", codec.version},
                     {"options", ctx.options},
                     {"external", externals[i]},
                     {"inputs", input_keys[i]},
                     {"summary", ctx.summary},
                     {"timing", {{"seconds", rec.seconds}}},
                     {"created_by", kCreatedBy}};
    if (component >= 0) manifest["component"] = component;
    try {
      const Artifact& artifact = *artifacts[i];
      cache->store(s.name, keys[i], manifest,
                   [&](const std::string& dir) { return codec.save(artifact, dir); }, replace[i]);
      rec.cache_dir = cache->entry_dir(s.name, keys[i]);
    } catch (const Error& e) {
      if (e.code() != ErrorCode::io) throw;
      core::log_warn("could not cache " + s.name + ": " + e.what());
    }
  }

  const ArtifactPtr& obtain(int i) {
    if (artifacts[i]) return artifacts[i];
    const StageDef& s = stage(i);
    if (cache) {
      try {
        artifacts[i] = registry.codec(s.output).load(cache->entry_dir(s.name, keys[i]));
        if (artifacts[i]) return artifacts[i];
      } catch (const std::exception& e) {
        core::log_warn("cache entry " + cache->entry_dir(s.name, keys[i]) + " unreadable (" + e.what() +
                       "); recomputing " + s.name);
        recs[i].note = std::string("cache entry unreadable (") + e.what() + "); recomputed";
        replace[i] = true;
      }
    }
    compute(i);
    return artifacts[i];
  }

  // run(), and when rsp fails with rsp.retry_with_sliver_flips on and features.refine_flip_slivers
  // off: once more from features with the flips (RspOptions::retry_with_sliver_flips).
  void run_with_retry(int first, int upto, const std::function<void(const StageRecord&)>& on_stage) {
    try {
      run(first, upto, on_stage);
      return;
    } catch (const StageError& e) {
      const int from = registry.stage_index("features");
      if (e.stage() != "rsp" || e.code() != ErrorCode::stage_failed || from < first || from > upto ||
          !config.stage_options("rsp").value("retry_with_sliver_flips", false) ||
          config.stage_options("features").value("refine_flip_slivers", true))
        throw;
      const int rsp_index = registry.stage_index("rsp");
      const double failed_seconds = recs[rsp_index].seconds;
      std::vector<double> failed_attempt(recs.size(), 0.0);  // what the first attempt computed, per stage
      for (int i = from; i <= rsp_index; ++i)
        if (!recs[i].cached) failed_attempt[i] = recs[i].seconds;
      const std::string first_error = e.what();
      core::log_warn(first_error + "; running features again with refine_flip_slivers = true, then the stages "
                                   "after it (rsp.retry_with_sliver_flips)");
      config.stages["features"]["refine_flip_slivers"] = true;
      for (int i = from; i <= last; ++i) {
        artifacts[i].reset();
        replace[i] = false;
        recs[i] = StageRecord{};
        recs[i].failed_attempt_seconds = failed_attempt[i];
      }
      make_keys(from);
      char secs[32];
      std::snprintf(secs, sizeof secs, "%.2f", failed_seconds);
      recs[from].note = "re-run with refine_flip_slivers = true after rsp failed (rsp.retry_with_sliver_flips; "
                        "first attempt: " + first_error + ")";
      recs[rsp_index].note = std::string("second attempt (features.refine_flip_slivers = true); the first failed "
                                         "after ") + secs + " s: " + first_error;
      try {
        run(from, upto, on_stage);
      } catch (const StageError& again) {
        throw StageError(again.stage(), again.code(),
                         std::string(again.what()) + " (after a retry with features.refine_flip_slivers = true; "
                                                     "first attempt: " + first_error + ")");
      }
    }
  }

  void run(int first, int upto, const std::function<void(const StageRecord&)>& on_stage) {
    for (int i = first; i <= upto; ++i) {
      const StageDef& s = stage(i);
      StageRecord& rec = recs[i];
      if (cache && !forced[i]) {
        auto t0 = std::chrono::steady_clock::now();
        ArtifactCache::Probe p = cache->probe(s.name, keys[i]);
        if (p.state == ArtifactCache::State::valid) {
          rec.cached = true;
          rec.seconds = seconds_since(t0);
          rec.cache_dir = cache->entry_dir(s.name, keys[i]);
          rec.summary = p.manifest.value("summary", Json::object());
          done = i;
          if (on_stage) on_stage(rec);
          continue;
        }
        if (p.state == ArtifactCache::State::corrupt) {
          core::log_warn("corrupt cache entry " + cache->entry_dir(s.name, keys[i]) + ": " + p.reason +
                         "; recomputing");
          rec.note = "corrupt cache entry (" + p.reason + "); recomputed";
          replace[i] = true;
        }
      }
      if (forced[i]) replace[i] = true;
      if (!artifacts[i]) compute(i);
      done = i;
      if (on_stage) on_stage(rec);
    }
  }
};

std::string component_context(const ComponentPiece& p, int n) {
  return "component " + std::to_string(p.index) + " of " + std::to_string(n) + " (" +
         std::to_string(p.artifact.mesh.num_faces()) + " faces): ";
}

}  // namespace

RunResult run_pipeline(const Config& config, const StageRegistry& registry, const RunOptions& options,
                       const std::function<void(const StageRecord&)>& on_stage) {
  const auto& stages = registry.stages();
  RSP_ASSERT(!stages.empty(), "no stages registered");
  validate_run_options(registry, options);
  int last = int(stages.size()) - 1;
  if (!options.until.empty()) last = registry.stage_index(options.until);
  bool force_all = false;
  std::vector<bool> forced(stages.size(), false);
  for (const auto& f : options.force) {
    if (f == "all") {
      force_all = true;
      continue;
    }
    forced[registry.stage_index(f)] = true;
  }
  if (force_all) std::fill(forced.begin(), forced.end(), true);
  const bool write_output = last == int(stages.size()) - 1 && !config.output.empty();
  int output_stage = -1;  // last stage whose artifact can be written as the output
  for (int i = int(stages.size()) - 1; i >= 0 && output_stage < 0; --i) {
    if (registry.codec(stages[i].output).write_output) output_stage = i;
  }
  if (write_output) {
    RSP_ASSERT(output_stage >= 0, "no stage of the pipeline produces an artifact that can be written as output");
    check_output_writable(config.output);
  }

  std::optional<ArtifactCache> cache;
  if (config.cache.enabled) {
    std::error_code ec;
    fs::create_directories(config.cache.dir, ec);
    if (ec || !fs::is_directory(config.cache.dir)) {
      core::log_warn("cache directory " + config.cache.dir + " cannot be created (" + ec.message() +
                     "); running without cache");
    } else {
      cache.emplace(config.cache.dir);
    }
  }
  ArtifactCache* cache_ptr = cache ? &*cache : nullptr;

  RunResult result;
  result.last_stage = stages[last].name;
  Chain whole(config, registry, cache_ptr, forced, last);
  whole.make_keys(0);

  const bool may_split = stages[0].name == "load" && registry.codec(stages[0].output).type == kMeshArtifactType &&
                         last > 0;
  if (!may_split) {
    whole.run_with_retry(0, last, on_stage);
  } else {
    whole.run(0, 0, on_stage);
  }
  const int num_components = may_split ? whole.recs[0].summary.value("components", 1) : 1;
  if (num_components <= 1) {
    if (may_split) whole.run_with_retry(1, last, on_stage);
    result.stages = whole.recs;
    if (write_output) {
      const StageDef& s = stages[output_stage];
      const ArtifactCodec& codec = registry.codec(s.output);
      const ArtifactPtr& final_artifact = whole.obtain(output_stage);
      codec.write_output(*final_artifact, config.output);
      result.output_written = true;
      result.output_path = config.output;
      result.output_stage = s.name;
    }
    return result;
  }

  // Several components: each runs the stages after load on its own (pipeline/components.h).
  const auto& loaded = artifact_value<MeshArtifact>(whole.obtain(0), "load");
  const std::vector<ComponentPiece> pieces = split_components(loaded, config.target);
  const Json& load_options = config.stage_options("load");
  const bool drop_small = load_options.value("small_components", std::string("keep")) == "drop";
  const bool keep_failed = load_options.value("failed_components", std::string("fail")) == "keep";
  const int n = static_cast<int>(pieces.size());
  std::vector<ComponentOutcome> outcomes(pieces.size());
  int remeshable = 0;
  for (const auto& p : pieces) remeshable += p.too_small ? 0 : 1;
  if (remeshable == 0) {
    double best = 0;
    for (const auto& p : pieces) best = std::max(best, p.expected_quads);
    throw StageError("load", ErrorCode::bad_config,
                     "all " + std::to_string(n) + " connected components are too small for one quad at the target "
                     "size (the largest would get " + std::to_string(best) + " quads); choose a larger target.faces "
                     "or a smaller target.edge_length");
  }
  std::vector<std::vector<std::string>> comp_keys(static_cast<size_t>(last + 1));
  std::vector<StageRecord> totals(static_cast<size_t>(last + 1));
  for (int i = 1; i <= last; ++i) {
    totals[i].stage = stages[i].name;
    totals[i].cached = true;
    totals[i].summary = {{"components", Json::array()}};
  }
  for (const auto& p : pieces) {
    ComponentRecord cr;
    cr.index = p.index;
    cr.faces = p.artifact.mesh.num_faces();
    cr.area = p.area_user;
    cr.area_share = p.area_share;
    cr.expected_quads = p.expected_quads;
    cr.target = p.target.to_json();
    ComponentOutcome& out = outcomes[p.index];
    out.index = p.index;
    if (p.too_small) {
      cr.status = out.status = drop_small ? "dropped" : "kept";
      core::log_warn(component_context(p, n) + "too small for one quad at the target size (" +
                     std::to_string(p.expected_quads) + " quads of the target edge length); " +
                     (drop_small ? "dropped from the output (load.small_components = drop)"
                                 : "kept as its input triangles, so the output is not pure quad "
                                   "(load.small_components = keep)"));
      result.components.push_back(std::move(cr));
      continue;
    }
    Config cc = config;
    cc.target = p.target;
    Chain chain(cc, registry, cache_ptr, forced, last);
    chain.context = component_context(p, n);
    chain.component = p.index;
    chain.num_components = n;
    chain.seed(0, make_artifact(p.artifact), component_seed_key(whole.keys[0], p.index));
    chain.make_keys(1);
    try {
      chain.run_with_retry(1, last, on_stage);
      if (write_output) {
        out.output = chain.obtain(output_stage);
        out.status = "remeshed";
      } else {
        out.status = last == int(stages.size()) - 1 ? "remeshed" : "stopped";
      }
    } catch (const StageError& e) {
      if (!keep_failed || e.code() == ErrorCode::internal) throw;
      core::log_warn(std::string(e.what()) + "; kept as its input triangles (load.failed_components = keep)");
      out.status = "failed_kept";
      cr.error = {{"stage", e.stage()}, {"error", core::error_code_name(e.code())}, {"message", e.what()}};
    }
    cr.status = out.status;
    for (int i = 1; i <= last; ++i) {
      const StageRecord& r = chain.recs[i];
      if (i > chain.done) break;  // not reached (a stage failed)
      cr.stages.push_back(r);
      comp_keys[i].push_back(r.key);
      totals[i].seconds += r.seconds;
      totals[i].failed_attempt_seconds += r.failed_attempt_seconds;
      totals[i].cached = totals[i].cached && r.cached;
      totals[i].summary["components"].push_back({{"component", p.index}, {"summary", r.summary}});
    }
    result.components.push_back(std::move(cr));
  }
  int succeeded = 0;
  const ComponentRecord* first_failure = nullptr;
  for (const auto& c : result.components) {
    succeeded += c.status == "remeshed" || c.status == "stopped";
    if (c.status == "failed_kept" && !first_failure) first_failure = &c;
  }
  if (succeeded == 0 && first_failure) {  // failed_components = keep, but nothing was remeshed at all
    throw StageError(first_failure->error.value("stage", std::string("load")), ErrorCode::stage_failed,
                     "no component could be remeshed (" + std::to_string(n) + " components); first failure: " +
                         first_failure->error.value("message", std::string()));
  }
  result.stages.push_back(whole.recs[0]);
  for (int i = 1; i <= last; ++i) {
    Json all = comp_keys[i];
    totals[i].key = core::sha256_hex(canonical_dump(all));
    result.stages.push_back(totals[i]);
  }
  if (write_output) {
    RSP_ASSERT(registry.codec(stages[output_stage].output).type == kExtractArtifactType,
               "several components: only a QuadMesh output can be merged, not " << registry.codec(stages[output_stage].output).type);
    result.merged_metrics = write_merged_output(config.output, pieces, outcomes);
    result.output_written = true;
    result.output_path = config.output;
    result.output_stage = stages[output_stage].name;
  }
  return result;
}

}  // namespace rsp::pipeline
