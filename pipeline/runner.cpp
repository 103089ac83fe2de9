#include "pipeline/runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>

#include "core/hash.h"
#include "core/log.h"
#include "pipeline/cache.h"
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

  RunResult result;
  result.last_stage = stages[last].name;
  std::vector<std::string> keys(last + 1);
  std::vector<Json> externals(last + 1), input_keys(last + 1);
  std::vector<ArtifactPtr> artifacts(last + 1);
  std::vector<bool> replace(last + 1, false);
  result.stages.resize(last + 1);

  auto stage_error = [&](const StageDef& s, const std::exception& e) -> StageError {
    if (auto* se = dynamic_cast<const StageError*>(&e)) return *se;
    if (auto* ce = dynamic_cast<const Error*>(&e)) return StageError(s.name, ce->code(), ce->what());
    return StageError(s.name, ErrorCode::internal, std::string("unexpected exception: ") + e.what());
  };

  // Keys first: they depend only on options, external inputs and the input stages' keys.
  for (int i = 0; i <= last; ++i) {
    const StageDef& s = stages[i];
    try {
      externals[i] = s.external_key ? s.external_key(config) : Json::object();
    } catch (const std::exception& e) {
      throw stage_error(s, e);
    }
    input_keys[i] = Json::object();
    for (const auto& in : s.inputs) input_keys[i][in] = keys[registry.stage_index(in)];
    keys[i] = stage_cache_key(s, registry.codec(s.output), config.stage_options(s.name), externals[i],
                              input_keys[i]);
    result.stages[i].stage = s.name;
    result.stages[i].key = keys[i];
  }

  std::function<const ArtifactPtr&(int)> obtain;
  std::function<void(int)> compute = [&](int i) {
    const StageDef& s = stages[i];
    StageRecord& rec = result.stages[i];
    std::vector<ArtifactPtr> inputs;
    for (const auto& in : s.inputs) inputs.push_back(obtain(registry.stage_index(in)));
    StageContext ctx{config, config.stage_options(s.name), std::move(inputs)};
    auto t0 = std::chrono::steady_clock::now();
    try {
      artifacts[i] = s.run(ctx);
      RSP_ASSERT(artifacts[i] != nullptr, "stage " << s.name << " returned no artifact");
    } catch (const std::exception& e) {
      throw stage_error(s, e);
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
    try {
      const Artifact& artifact = *artifacts[i];
      cache->store(s.name, keys[i], manifest,
                   [&](const std::string& dir) { return codec.save(artifact, dir); }, replace[i]);
      rec.cache_dir = cache->entry_dir(s.name, keys[i]);
    } catch (const Error& e) {
      if (e.code() != ErrorCode::io) throw;
      core::log_warn("could not cache " + s.name + ": " + e.what());
    }
  };
  obtain = [&](int i) -> const ArtifactPtr& {
    if (artifacts[i]) return artifacts[i];
    const StageDef& s = stages[i];
    if (cache) {
      try {
        artifacts[i] = registry.codec(s.output).load(cache->entry_dir(s.name, keys[i]));
        if (artifacts[i]) return artifacts[i];
      } catch (const std::exception& e) {
        core::log_warn("cache entry " + cache->entry_dir(s.name, keys[i]) + " unreadable (" + e.what() +
                       "); recomputing " + s.name);
        result.stages[i].note = std::string("cache entry unreadable (") + e.what() + "); recomputed";
        replace[i] = true;
      }
    }
    compute(i);
    return artifacts[i];
  };

  for (int i = 0; i <= last; ++i) {
    const StageDef& s = stages[i];
    StageRecord& rec = result.stages[i];
    if (cache && !forced[i]) {
      auto t0 = std::chrono::steady_clock::now();
      ArtifactCache::Probe p = cache->probe(s.name, keys[i]);
      if (p.state == ArtifactCache::State::valid) {
        rec.cached = true;
        rec.seconds = seconds_since(t0);
        rec.cache_dir = cache->entry_dir(s.name, keys[i]);
        rec.summary = p.manifest.value("summary", Json::object());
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
    if (on_stage) on_stage(rec);
  }

  if (write_output) {
    const StageDef& s = stages[output_stage];
    const ArtifactCodec& codec = registry.codec(s.output);
    const ArtifactPtr& final_artifact = obtain(output_stage);
    codec.write_output(*final_artifact, config.output);
    result.output_written = true;
    result.output_path = config.output;
    result.output_stage = s.name;
  }
  return result;
}

}  // namespace rsp::pipeline
