// Performance of the `features` and `frame_field` stages (issue 10: "a few seconds" on the
// 86k-face armadillo on this 2-core machine). Meshes from RSP_SHARED_DATA_DIR.
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "core/mesh_io.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"

namespace {

using namespace rsp;

const core::Mesh& mesh(const std::string& name) {
  static std::map<std::string, core::Mesh> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, core::read_mesh(std::string(RSP_SHARED_DATA_DIR) + "/" + name)).first;
  return it->second;
}

const stages::FeatureMesh& feature_mesh(const std::string& name) {
  static std::map<std::string, stages::FeatureMesh> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, stages::detect_features(mesh(name), {})).first;
  return it->second;
}

void features(benchmark::State& state, const std::string& name) {
  const core::Mesh& m = mesh(name);
  stages::FeaturesReport rep;
  for (auto _ : state) benchmark::DoNotOptimize(stages::detect_features(m, {}, &rep));
  state.counters["faces"] = m.num_faces();
  state.counters["sharp_kept"] = rep.num_sharp_edges_kept;
  state.counters["sharp_dropped"] = rep.num_sharp_edges_dropped;
}

void frame_field(benchmark::State& state, const std::string& name, stages::FrameFieldMode mode) {
  const stages::FeatureMesh& fm = feature_mesh(name);
  stages::FrameFieldOptions opt;
  opt.mode = mode;
  stages::FrameFieldReport rep;
  for (auto _ : state) benchmark::DoNotOptimize(stages::compute_frame_field(fm, opt, &rep));
  state.counters["faces"] = fm.mesh.num_faces();
  state.counters["cones"] = rep.num_cones;
}

void both(benchmark::State& state, const std::string& name) {
  const core::Mesh& m = mesh(name);
  for (auto _ : state) {
    const stages::FeatureMesh fm = stages::detect_features(m, {});
    benchmark::DoNotOptimize(stages::compute_frame_field(fm, {}));
  }
}

}  // namespace

BENCHMARK_CAPTURE(features, armadillo, std::string("armadillo.obj"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(features, fandisk, std::string("fandisk.obj"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(frame_field, armadillo_smooth, std::string("armadillo.obj"), stages::FrameFieldMode::smooth)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(frame_field, armadillo_curvature, std::string("armadillo.obj"), stages::FrameFieldMode::curvature)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(frame_field, fandisk_smooth, std::string("fandisk.obj"), stages::FrameFieldMode::smooth)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(frame_field, fandisk_curvature, std::string("fandisk.obj"), stages::FrameFieldMode::curvature)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(both, armadillo, std::string("armadillo.obj"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(both, fandisk, std::string("fandisk.obj"))->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
