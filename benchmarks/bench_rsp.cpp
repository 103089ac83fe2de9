// Performance benchmark of the rsp solve (issue 3): spherified cubes of ~5k, 20k, 50k, 100k
// triangles with the cube-chart cross field (8 cones), default options (isometric + eps 1e-2),
// zero start. Each (size, KKT method) runs in a forked child, so peak memory is per case.
// Prints wall and CPU time (all threads), Newton iterations, peak RSS, factorizations and CPU time
// per factorization, and the growth exponent of CPU time vs |F|; times the numpy prototype on the
// smallest case. Target on the 2-core dev machine: <= 3 s at 50k triangles, < 2 GB at 100k.
// Usage: rsp_bench_rsp [--sizes 20,41,65,91] [--methods schur,ldlt] [--ldlt-max-faces 60000]
//                      [--no-prototype] [--phases]
// (make_spherified_cube(n) has 12 n^2 triangles: 20 -> 4800, 41 -> 20172, 65 -> 50700, 91 -> 99372.)
// Methods: schur = supernodal LL^T of the primal Schur complement + GMRES (default solver),
// ldlt = the previous simplicial LDL^T of the quasi-definite KKT
// (RSP_KKT_METHOD=ldlt). --phases adds a line of CPU seconds per phase (pattern, assembly,
// evaluation, S refill, symbolic analysis, numeric factorization, Krylov solve).
// KKT solver knobs for comparisons in the same binary (environment, rsp_kkt_solver.h):
// RSP_KKT_RETRY_DC=0 (session-7 order after a failed Cholesky: diagonal shifts only),
// RSP_KKT_REUSE_BUDGET=N (lagged factorization, N GMRES iterations), RSP_KKT_TAU=X (dc scale),
// OPENBLAS_NUM_THREADS=N (BLAS threads of the supernodal factorization; default 1),
// RSP_CHOLMOD_OPENMP=1 (CHOLMOD's own OpenMP regions, serial by default: core/sparse_solver.cpp),
// OPENBLAS_CORETYPE=X (OpenBLAS kernels; this machine's environment pins Haswell).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "core/sparse_solver.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/rsp/rsp_kkt_solver.h"
#include "stages/rsp/rsp_solver.h"

namespace {

struct Result {
  int ok = 0;
  int faces = 0, iterations = 0, factorizations = 0, reuses = 0, krylov = 0, fallbacks = 0;
  double wall = 0, cpu = 0, factor_cpu = 0, max_g = 0, nnz_factor = 0, flops = 0, peak_mb = 0;
  // CPU seconds per phase (kkt_solver_totals / kkt_problem_times).
  double kkt_pattern = 0, assemble = 0, evaluate = 0, s_pattern = 0, refill = 0, analyze = 0, numeric = 0,
         failed_s = 0, krylov_s = 0;
  int failed = 0, evaluations = 0, repeated = 0;
};

double process_cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

// Runs in the child: one solve at cube resolution n.
Result run_case(int n) {
  Result r;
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
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_seconds();
  const rsp::stages::RspSolution sol = rsp::stages::solve_rsp(topo, geom, field, {}, options);
  r.cpu = process_cpu_seconds() - c0;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& tot = rsp::stages::rsp_detail::kkt_solver_totals();
  r.ok = sol.converged ? 1 : 0;
  r.faces = topo.num_faces();
  r.iterations = sol.iterations;
  r.max_g = sol.max_residual;
  r.factorizations = tot.factorizations;
  r.reuses = tot.reuses;
  r.krylov = tot.krylov_iterations;
  r.fallbacks = tot.ldlt_fallbacks + tot.lu_fallbacks;
  r.factor_cpu = tot.factor_seconds;
  r.nnz_factor = tot.nnz_factor;
  r.flops = tot.flops;
  const auto& pt = rsp::stages::rsp_detail::kkt_problem_times();
  r.kkt_pattern = pt.pattern_seconds;
  r.assemble = pt.assemble_seconds;
  r.evaluate = pt.evaluate_seconds;
  r.evaluations = pt.evaluations;
  r.s_pattern = tot.pattern_seconds;
  r.refill = tot.refill_seconds;
  r.analyze = tot.analyze_seconds;
  r.numeric = tot.numeric_seconds;
  r.failed = tot.failed_factorizations;
  r.failed_s = tot.failed_seconds;
  r.repeated = tot.repeated_skipped;
  r.krylov_s = tot.solve_seconds;
  return r;
}

// Forks, runs the case with RSP_KKT_METHOD=method, returns the child's result and peak RSS.
Result run_forked(int n, const std::string& method) {
  int fd[2];
  std::fflush(stdout);
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    setenv("RSP_KKT_METHOD", method.c_str(), 1);
    Result r;
    try {
      r = run_case(n);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_rsp: n=%d %s failed: %s\n", n, method.c_str(), e.what());
    }
    if (write(fd[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(2);
    _exit(0);
  }
  close(fd[1]);
  Result r;
  const ssize_t got = read(fd[0], &r, sizeof r);
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  if (got != static_cast<ssize_t>(sizeof r)) return {};
  r.peak_mb = ru.ru_maxrss / 1024.0;  // Linux: KiB; the child's own peak
  return r;
}

// The numpy prototype (shared/prototype) on its spherified cube at resolution n: newton_kkt only.
void time_prototype(int n, const Result* ref) {
  const std::string proto = std::string(RSP_SHARED_DATA_DIR) + "/../../prototype";
  const std::string script = "/tmp/rsp_bench_prototype_" + std::to_string(getpid()) + ".py";
  {
    std::ofstream py(script);
    py << "import sys, time\nsys.path.insert(0, '" << proto << "')\n"
       << "try:\n    import numpy as np\nexcept ImportError:\n    print('SKIP numpy missing'); sys.exit(0)\n"
       << "from rspcore import RSPSystem, reference_from_cross, omega0_and_jumps, corner_signs\n"
       << "from meshes import spherified_cube_mesh\nfrom solver import IsoObjective, newton_kkt\n"
       << "m, fid, axes = spherified_cube_mesh(" << n << ")\n"
       << "W = np.array([axes[fid[f]][0] for f in range(m.nf)])\nW = W - np.sum(W * m.N, 1)[:, None] * m.N\n"
       << "phi, tree = reference_from_cross(m, m.angle_in_face(W), seed=0)\n"
       << "om, k = omega0_and_jumps(m, phi)\ns, odd = corner_signs(m, k)\n"
       << "S = RSPSystem(m, phi, om, s)\nobj = IsoObjective(m, s, eps=1e-2)\n"
       << "w0, c0 = time.perf_counter(), time.process_time()\n"
       << "x, lam, hist = newton_kkt(S, obj, np.zeros(S.n), itmax=60, tol=1e-10, reg_x=1e-8, verbose=False)\n"
       << "print('OK', m.nf, len(hist), time.perf_counter() - w0, time.process_time() - c0, hist[-1][2])\n";
  }
  FILE* p = popen(("/usr/bin/python3 " + script + " 2>&1").c_str(), "r");
  std::string out;
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  if (p) pclose(p);
  std::remove(script.c_str());
  std::istringstream is(out.substr(out.rfind("OK") == std::string::npos ? 0 : out.rfind("OK")));
  std::string tag;
  int faces = 0, its = 0;
  double wall = 0, cpu = 0, g = 0;
  if (!(is >> tag >> faces >> its >> wall >> cpu >> g) || tag != "OK") {
    std::printf("\nprototype: skipped (%s)\n", out.empty() ? "no output" : out.substr(0, 200).c_str());
    return;
  }
  std::printf("\nprototype (numpy, %s): %d faces, %d its, wall %.2f s, CPU %.2f s, max|G| %.1e", proto.c_str(), faces, its,
              wall, cpu, g);
  if (ref && ref->cpu > 0) std::printf("  -> C++ (first method) is %.1fx faster in CPU time", cpu / ref->cpu);
  std::printf("\n");
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {20, 41, 65, 91};
  std::vector<std::string> methods = {"schur", "ldlt"};
  int ldlt_max_faces = 60000;  // the legacy path at 100k takes minutes: skipped unless asked
  bool prototype = true;
  bool phases = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--sizes" && a + 1 < argc) {
      sizes.clear();
      for (const auto& s : split(argv[++a])) sizes.push_back(std::atoi(s.c_str()));
    } else if (arg == "--methods" && a + 1 < argc) {
      methods = split(argv[++a]);
    } else if (arg == "--ldlt-max-faces" && a + 1 < argc) {
      ldlt_max_faces = std::atoi(argv[++a]);
    } else if (arg == "--no-prototype") {
      prototype = false;
    } else if (arg == "--phases") {
      phases = true;
    } else {
      std::fprintf(stderr, "usage: %s [--sizes 20,41,65,91] [--methods schur,ldlt] [--ldlt-max-faces N] [--no-prototype] [--phases]\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf("rsp solve benchmark: spherified cube, default options; BLAS %s; %ld cores online\n",
              rsp::core::blas_backend().c_str(), sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("%-6s %8s %4s %9s %9s %8s %7s %8s %9s %6s %9s %9s %8s %7s\n", "method", "faces", "its", "wall_s", "cpu_s",
              "peak_MB", "factors", "reuse", "cpu/fact", "krylov", "nnz(L)", "flops", "max|G|", "cpu_exp");
  std::vector<std::vector<Result>> table(methods.size());
  for (int n : sizes)
    for (size_t m = 0; m < methods.size(); ++m) {
      if (methods[m] == "ldlt" && 12 * n * n > ldlt_max_faces) {
        std::printf("%-6s %8d  (skipped: > --ldlt-max-faces %d)\n", methods[m].c_str(), 12 * n * n, ldlt_max_faces);
        continue;
      }
      const Result r = run_forked(n, methods[m]);
      if (!r.faces) {
        std::printf("%-6s n=%d: failed\n", methods[m].c_str(), n);
        continue;
      }
      std::printf("%-6s %8d %4d %9.2f %9.2f %8.1f %7d %8d %9.3f %6d %9.3g %9.3g %8.1e", methods[m].c_str(), r.faces,
                  r.iterations, r.wall, r.cpu, r.peak_mb, r.factorizations, r.reuses,
                  r.factorizations ? r.factor_cpu / r.factorizations : 0.0, r.krylov, r.nnz_factor, r.flops, r.max_g);
      if (!table[m].empty()) {
        const Result& q = table[m].back();
        std::printf(" %7.2f", std::log(r.cpu / q.cpu) / std::log(double(r.faces) / q.faces));
      }
      if (!r.ok) std::printf("  NOT CONVERGED");
      if (r.fallbacks) std::printf("  (%d fallbacks)", r.fallbacks);
      std::printf("\n");
      if (phases)
        std::printf("       phases (CPU s): kkt pattern %.2f, assemble %.2f, evaluate %.2f (%d), S pattern %.2f, "
                    "S refill %.2f, analyze %.2f, numeric %.2f (failed %d: %.2f; repeated matrix, skipped: %d), krylov %.2f, "
                    "other %.2f\n",
                    r.kkt_pattern, r.assemble, r.evaluate, r.evaluations, r.s_pattern, r.refill, r.analyze, r.numeric,
                    r.failed, r.failed_s, r.repeated, r.krylov_s,
                    r.cpu - (r.kkt_pattern + r.assemble + r.evaluate + r.s_pattern + r.refill + r.analyze + r.numeric +
                             r.krylov_s));
      std::fflush(stdout);
      table[m].push_back(r);
    }
  // Growth exponent of CPU time over the whole size range (least-squares slope of log cpu vs log faces).
  for (size_t m = 0; m < methods.size(); ++m) {
    if (table[m].size() < 2) continue;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double cnt = static_cast<double>(table[m].size());
    for (const Result& r : table[m]) {
      const double lx = std::log(double(r.faces)), ly = std::log(r.cpu);
      sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    }
    std::printf("growth exponent %s (CPU, least squares over %d sizes): %.2f\n", methods[m].c_str(),
                static_cast<int>(table[m].size()), (cnt * sxy - sx * sy) / (cnt * sxx - sx * sx));
  }
  // Speed-up of the first method over the others at equal sizes (CPU time, same run).
  for (size_t m = 1; m < methods.size(); ++m)
    for (const Result& b : table[m])
      for (const Result& a : table[0])
        if (a.faces == b.faces)
          std::printf("speed-up %s / %s at %d faces: %.1fx CPU, %.1fx wall\n", methods[0].c_str(), methods[m].c_str(),
                      a.faces, b.cpu / a.cpu, b.wall / a.wall);
  if (prototype && !sizes.empty()) time_prototype(sizes.front(), table[0].empty() ? nullptr : &table[0].front());
  return 0;
}
