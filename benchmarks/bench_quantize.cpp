// Quantize timing (issue 5 "Performance"): 4k target quads on a ~17k-triangle MAMBO model (M4, 23
// flipped triangles after integrate) and on spot. The earlier stages run once, outside the timing;
// RSP_BENCH_RSP_CACHE=DIR reads DIR/<mesh>.rsp (the rsp_param_census format) instead of solving rsp.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "benchmarks/census_io.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "quantize/from_integrate.h"
#include "quantize/quantize.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/integrate/integrate.h"
#include "stages/rsp/rsp_solver.h"

namespace {

using namespace rsp;

using bench::read_vec;

// Seamless map of a shared mesh after integrate (nullptr when missing or rsp fails).
const quantize::SeamlessMap* seamless_map(const std::string& rel) {
  static std::map<std::string, std::unique_ptr<quantize::SeamlessMap>> cache;
  auto it = cache.find(rel);
  if (it != cache.end()) return it->second.get();
  std::unique_ptr<quantize::SeamlessMap>& slot = cache[rel];
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/" + rel;
  if (!std::ifstream(path).good()) return nullptr;
  core::Mesh mesh = core::read_mesh(path);
  core::normalize_area(mesh);
  stages::FeaturesOptions unremeshed;  // the model's own triangles (auto remeshes M4: narrow strips)
  unremeshed.remesh = stages::FeaturesRemesh::off;
  const stages::FeatureMesh fm = stages::detect_features(mesh, unremeshed);
  const stages::FrameField field = stages::compute_frame_field(fm);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  stages::RspSolution sol;
  const char* dir = std::getenv("RSP_BENCH_RSP_CACHE");
  const std::string name = rel.substr(rel.find_last_of('/') + 1);
  std::ifstream cached(dir ? std::string(dir) + "/" + name + ".rsp" : std::string(), std::ios::binary);
  if (!(cached && read_vec(cached, sol.u, topo.num_vertices()) && read_vec(cached, sol.v, topo.num_vertices()) &&
        read_vec(cached, sol.theta, topo.num_faces()))) {
    sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, stages::RspOptions{});
    if (!sol.converged) return nullptr;
  }
  const stages::CutGraph cut = stages::build_cut_graph(topo, field);
  const stages::Parameterization p =
      stages::integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v, sol.theta, {});
  slot = std::make_unique<quantize::SeamlessMap>(
      quantize::seamless_map_from_integrate(fm.mesh, p, fm.edge_constrained, field));
  return slot.get();
}

void run(benchmark::State& state, const std::string& rel, double target) {
  const quantize::SeamlessMap* map = seamless_map(rel);
  if (!map) {
    state.SkipWithError(("mesh missing or rsp failed: " + rel).c_str());
    return;
  }
  quantize::QuantizeOptions opt;
  opt.target_faces = target;
  long long quads = 0;
  int steps = 0, flips = 0;
  bool failed = false;
  std::string error;
  for (auto _ : state) {
    try {
      const quantize::QuantizeResult r = quantize::quantize_seamless_map(*map, opt);
      quads = r.report.expected_quads;
      steps = r.report.scale_steps;
      flips = r.report.flips_before;
    } catch (const std::exception& ex) {
      failed = true;  // timed anyway: a failure explores every scale, the slowest case
      error = ex.what();
    }
  }
  state.counters["failed"] = failed ? 1 : 0;
  if (failed) state.SetLabel("quantize failed: " + error.substr(0, 120));
  state.counters["faces"] = map->mesh.num_faces();
  state.counters["quads"] = double(quads);
  state.counters["scale_steps"] = steps;
  state.counters["flips_in"] = flips;
}

void BM_QuantizeM4_4k(benchmark::State& state) { run(state, "mambo/M4.obj", 4000); }
void BM_QuantizeM1_4k(benchmark::State& state) { run(state, "mambo/M1.obj", 4000); }
void BM_QuantizeSpot_4k(benchmark::State& state) { run(state, "spot.obj", 4000); }

}  // namespace

BENCHMARK(BM_QuantizeM4_4k)->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_QuantizeM1_4k)->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_QuantizeSpot_4k)->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();

BENCHMARK_MAIN();
