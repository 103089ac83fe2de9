// Helpers for the pipeline tests: scratch directories, file I/O, a test-only stage.
#pragma once
#include <stdlib.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "pipeline/mesh_artifact.h"
#include "pipeline/option_table.h"
#include "pipeline/registry.h"

namespace rsp::testing {

// A fresh directory under /tmp, removed on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rsp-pipeline-test-XXXXXX").string();
    char* p = mkdtemp(tmpl.data());
    if (!p) throw std::runtime_error("mkdtemp failed");
    path_ = p;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (std::filesystem::path(path_) / name).string(); }

 private:
  std::string path_;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

inline std::string spot_path() { return std::string(RSP_SOURCE_DIR) + "/examples/spot.obj"; }

// Test-only stage "scale": multiplies the normalized mesh by `factor` (not part of the product).
struct ScaleOptions {
  double factor = 1.0;  // multiplier of every coordinate
  bool fail = false;    // throw Error(stage_failed) instead of computing
};

inline std::atomic<int>& scale_stage_runs() {
  static std::atomic<int> runs{0};
  return runs;
}

inline const pipeline::OptionTable<ScaleOptions>& scale_options_table() {
  static const auto table = pipeline::OptionTable<ScaleOptions>("scale")
                                .number("factor", &ScaleOptions::factor, "Coordinate multiplier.",
                                        pipeline::Range::greater_than(0.0))
                                .boolean("fail", &ScaleOptions::fail, "Fail on purpose.");
  return table;
}

inline void register_scale_stage(pipeline::StageRegistry& registry) {
  pipeline::StageDef s;
  s.name = "scale";
  s.version = 1;
  s.options = &scale_options_table();
  s.inputs = {"load"};
  s.output = pipeline::kMeshArtifactType;
  s.doc = "Test stage.";
  s.run = [](pipeline::StageContext& ctx) -> pipeline::ArtifactPtr {
    ++scale_stage_runs();
    ScaleOptions o = scale_options_table().to_struct(ctx.options);
    if (o.fail) throw core::Error(core::ErrorCode::stage_failed, "scale failed on purpose");
    pipeline::MeshArtifact m = pipeline::artifact_value<pipeline::MeshArtifact>(ctx.inputs.at(0), "load");
    m.mesh.vertices *= o.factor;
    m.transform.scale *= o.factor;  // keeps the output in the user's units unchanged
    ctx.summary = {{"factor", o.factor}};
    return pipeline::make_artifact(std::move(m));
  };
  registry.add_stage(std::move(s));
}

}  // namespace rsp::testing
