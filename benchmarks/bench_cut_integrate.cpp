// Benchmark of the `cut` and `integrate` stages (issue 4, "Performance"): spot, fandisk and
// armadillo_50k from shared/data, normalized to area 1, features -> frame_field with default
// options. Two field sets per mesh:
//   smooth: compute_frame_field(detect_features(mesh)) (the pipeline default),
//   axis:   projection of the world axis least aligned with the normal (many cones: the stress case
//           of the previous report, 995 cones on armadillo_50k).
// (u, v, theta) = 0 unless RSP_BENCH_SOLVE=1 (then solve_rsp with default options, smooth field only;
// integrate then also times the real targets). Meshes that are missing are skipped.
// Measured 2026-12-14 on the shared 2-core box (load ~4), wall / CPU:
//   integrate armadillo_50k axis (995 cones)   9647 / 8754 ms before (chained T, 680k nnz)  ->  391 / 348 ms
//   integrate armadillo_50k smooth (157 cones) 1668 /  852 ms before                        ->  261 / 243 ms
//   integrate fandisk smooth 131 / 71 -> 53 / 50 ms; cut: 0.5 ms (spot) .. 9 ms (armadillo axis).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/integrate/integrate.h"
#include "stages/integrate/param_report.h"
#include "stages/rsp/rsp_solver.h"

namespace {

using namespace rsp;

struct Input {
  stages::FeatureMesh fm;
  std::unique_ptr<core::HalfedgeMesh> topo;
  core::Geometry geom;
  stages::FrameField field;
  std::vector<double> u, v, theta;
  double rsp_seconds = 0;
};

std::map<std::string, std::unique_ptr<Input>> g_inputs;

// Returns nullptr when the mesh file is missing.
Input* get_input(const std::string& name, bool axis_field) {
  const std::string key = name + (axis_field ? "/axis" : "/smooth");
  auto it = g_inputs.find(key);
  if (it != g_inputs.end()) return it->second.get();
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/" + name;
  if (!std::ifstream(path)) return nullptr;
  auto in = std::make_unique<Input>();
  core::Mesh mesh = core::read_mesh(path);
  core::normalize_area(mesh);
  in->fm = stages::detect_features(mesh);
  in->topo = std::make_unique<core::HalfedgeMesh>(in->fm.mesh.triangles, in->fm.mesh.num_vertices());
  in->geom = core::compute_geometry(in->fm.mesh, *in->topo);
  const int nf = in->topo->num_faces();
  if (axis_field) {
    std::vector<double> xi(nf);
    for (int f = 0; f < nf; ++f) {
      const core::Vec3& n = in->geom.face_normal[f];
      int a = 0;
      n.cwiseAbs().maxCoeff(&a);
      core::Vec3 w = core::Vec3::Unit((a + 1) % 3);
      w -= w.dot(n) * n;
      xi[f] = in->geom.angle_in_face(f, w);
    }
    in->fm.edge_constrained.assign(in->topo->num_edges(), 0);  // no alignment for the axis field
    in->field = stages::build_reference_frame(*in->topo, in->geom, xi, in->fm.edge_constrained, 0);
  } else {
    in->field = stages::compute_frame_field(in->fm);
  }
  in->u.assign(in->topo->num_vertices(), 0.0);
  in->v.assign(in->topo->num_vertices(), 0.0);
  in->theta.assign(nf, 0.0);
  const char* solve = std::getenv("RSP_BENCH_SOLVE");
  if (!axis_field && solve && std::string(solve) == "1") {
    const auto t0 = std::chrono::steady_clock::now();
    const stages::RspSolution sol =
        stages::solve_rsp(*in->topo, in->geom, in->field, in->fm.edge_constrained, stages::RspOptions{});
    in->rsp_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    in->u = sol.u;
    in->v = sol.v;
    in->theta = sol.theta;
  }
  Input* raw = in.get();
  g_inputs[key] = std::move(in);
  return raw;
}

void BM_Cut(benchmark::State& state, const std::string& name, bool axis) {
  Input* in = get_input(name, axis);
  if (!in) {
    state.SkipWithError(("missing " + name).c_str());
    return;
  }
  stages::CutGraph cut;
  for (auto _ : state) {
    cut = stages::build_cut_graph(*in->topo, in->field);
    benchmark::DoNotOptimize(cut.corner_copy.data());
  }
  state.counters["faces"] = in->topo->num_faces();
  state.counters["cones"] = static_cast<double>(in->field.cones.size() + in->field.boundary_cones.size());
  state.counters["cut_edges"] = cut.num_cut_edges;
  state.counters["arcs"] = static_cast<double>(cut.arcs.size());
}

void BM_Integrate(benchmark::State& state, const std::string& name, bool axis) {
  Input* in = get_input(name, axis);
  if (!in) {
    state.SkipWithError(("missing " + name).c_str());
    return;
  }
  const stages::CutGraph cut = stages::build_cut_graph(*in->topo, in->field);
  stages::Parameterization p;
  for (auto _ : state) {
    p = stages::integrate_parameterization(*in->topo, in->geom, in->field, in->fm.edge_constrained, cut, in->u,
                                           in->v, in->theta);
    benchmark::DoNotOptimize(p.corner_uv.data());
  }
  const stages::ParamReport rep =
      stages::compute_param_report(*in->topo, in->geom, in->field, p, in->u, in->v, in->theta);
  state.counters["faces"] = in->topo->num_faces();
  state.counters["cones"] = static_cast<double>(in->field.cones.size() + in->field.boundary_cones.size());
  state.counters["seam_res"] = p.seam_residual;
  state.counters["align_res"] = p.alignment_residual;
  state.counters["flips"] = rep.flipped_triangles;
  state.counters["deferred"] = p.num_deferred_rows;
  state.counters["nnz_T"] = static_cast<double>(p.reduction_nonzeros);
  state.counters["rsp_s"] = in->rsp_seconds;
  state.counters["nnz_M"] = static_cast<double>(p.reduced_nonzeros);
  state.counters["free"] = p.num_free_variables;
}

const char* const kMeshes[] = {"spot.obj", "fandisk.obj", "armadillo_50k.obj"};

int register_all() {
  for (const char* m : kMeshes)
    for (bool axis : {false, true}) {
      const std::string suffix = std::string(m) + (axis ? "/axis" : "/smooth");
      benchmark::RegisterBenchmark(("BM_Cut/" + suffix).c_str(), BM_Cut, std::string(m), axis)
          ->Unit(benchmark::kMillisecond)
          ->MinTime(0.2);
      benchmark::RegisterBenchmark(("BM_Integrate/" + suffix).c_str(), BM_Integrate, std::string(m), axis)
          ->Unit(benchmark::kMillisecond)
          ->MinTime(0.2);
    }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
