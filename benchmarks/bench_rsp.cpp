// Performance benchmark of the rsp solve (issue 3): spherified cubes of ~5k, 20k, 50k, 100k
// triangles with the cube-chart cross field (8 cones), default options (isometric + eps 1e-2),
// zero start. Prints time, Newton iterations, peak RSS and the growth exponent of time vs |F|.
// Target on the 2-core dev machine: <= 3 s at 50k triangles.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/rsp/rsp_solver.h"

namespace {

struct Row {
  int faces;
  int iterations;
  double seconds;
  double peak_mb;
};
std::vector<Row> g_rows;

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;  // Linux: KiB
}

void BM_SolveRsp(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  rsp::core::Mesh mesh = rsp::core::make_spherified_cube(n);
  rsp::core::normalize_area(mesh);
  const rsp::core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const rsp::core::Geometry geom = rsp::core::compute_geometry(mesh, topo);
  // Cross field: first chart axis of the cube face the triangle came from (dominant centroid axis).
  std::vector<double> xi(topo.num_faces());
  for (int f = 0; f < topo.num_faces(); ++f) {
    rsp::core::Vec3 c = rsp::core::Vec3::Zero();
    for (int k = 0; k < 3; ++k) c += mesh.vertices.row(mesh.triangles(f, k)).transpose();
    int ax = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(c[k]) > std::abs(c[ax])) ax = k;
    rsp::core::Vec3 a1 = rsp::core::Vec3::Zero();
    a1[(ax + 1) % 3] = 1.0;
    xi[f] = geom.angle_in_face(f, a1);
  }
  const rsp::stages::FrameField field = rsp::stages::build_reference_frame(topo, geom, xi, {}, 0);
  rsp::stages::RspOptions options;
  rsp::stages::RspSolution sol;
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    sol = rsp::stages::solve_rsp(topo, geom, field, {}, options);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(sol.u.data());
  }
  state.counters["faces"] = topo.num_faces();
  state.counters["newton_its"] = sol.iterations;
  state.counters["max_G"] = sol.max_residual;
  state.counters["peak_MB"] = peak_rss_mb();
  g_rows.push_back({topo.num_faces(), sol.iterations, seconds, peak_rss_mb()});
}
// make_spherified_cube(n) has 12 n^2 triangles: 20 -> 4800, 41 -> 20172, 65 -> 50700, 91 -> 99372.
BENCHMARK(BM_SolveRsp)->Arg(20)->Arg(41)->Arg(65)->Arg(91)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\n%10s %8s %10s %10s %10s\n", "faces", "its", "seconds", "s/it", "peak_MB");
  for (size_t k = 0; k < g_rows.size(); ++k) {
    const Row& r = g_rows[k];
    std::printf("%10d %8d %10.3f %10.3f %10.1f", r.faces, r.iterations, r.seconds, r.seconds / r.iterations, r.peak_mb);
    if (k > 0)
      std::printf("   growth exponent %.2f",
                  std::log(r.seconds / g_rows[k - 1].seconds) / std::log(double(r.faces) / g_rows[k - 1].faces));
    std::printf("\n");
  }
  return 0;
}
