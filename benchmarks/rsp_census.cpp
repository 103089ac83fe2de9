// Convergence census of features -> frame_field -> rsp with default options (issues 3 and 8): per mesh
// faces, sharp edges kept / dropped by the noise filter, cones, Newton iterations, final max|G|, LU
// fallbacks, steps taken by the merit line search fallback, time per stage and the status.
// Usage:
//   rsp_census [--no-features] [--authors-only] [--max-iterations N] [--no-header] [--verbose] [mesh ...]
//     default meshes: every .obj / .off in the shared mesh folder and its mambo/ sub-folder
//   --no-features: sharp-edge detection off (gauge-singular case on closed meshes, issue 8)
//   --authors-only: the authors' step rule without the merit fallback (RspOptions::merit_fallback)
// Invalid inputs (e.g. cow.obj, non-manifold) are reported with the load error and the census goes on.
// Run one mesh per process under `timeout` for a per-mesh time limit (scripts in the rsp note).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/load/load_stage.h"
#include "stages/rsp/rsp_solver.h"

namespace {

using namespace rsp;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Flags {
  bool no_features = false;
  bool verbose = false;
  bool authors_only = false;  // RspOptions::merit_fallback = false
  int max_iterations = 0;     // 0 = default
};

void census(const std::string& path, const Flags& flags) {
  const std::string name = std::filesystem::path(path).filename().string();
  double t_load = 0, t_feat = 0, t_field = 0, t_rsp = 0;
  std::string stage = "load";
  int faces = 0, kept = 0, dropped = 0, cones = 0;
  try {
    auto t0 = Clock::now();
    const stages::LoadResult loaded = stages::load_mesh(path);
    t_load = since(t0);
    faces = static_cast<int>(loaded.mesh.triangles.rows());
    stage = "features";
    stages::FeaturesOptions fo;
    if (flags.no_features) fo.sharp_angle_deg = 180.0;
    stages::FeaturesReport frep;
    t0 = Clock::now();
    const stages::FeatureMesh fm = stages::detect_features(loaded.mesh, fo, &frep);
    t_feat = since(t0);
    kept = frep.num_sharp_edges_kept;
    dropped = frep.num_sharp_edges_dropped;
    stage = "frame_field";
    t0 = Clock::now();
    const stages::FrameField field = stages::compute_frame_field(fm);
    t_field = since(t0);
    cones = static_cast<int>(field.cones.size() + field.boundary_cones.size());
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
    stage = "rsp";
    stages::RspOptions ro;
    ro.verbose = flags.verbose;
    ro.merit_fallback = !flags.authors_only;
    if (flags.max_iterations > 0) ro.max_iterations = flags.max_iterations;
    t0 = Clock::now();
    const stages::RspSolution sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, ro);
    t_rsp = since(t0);
    std::printf("%-22s %6d %6d %5d/%-5d %5d %4d %9.2e %3d %4d %6.2f %6.2f %6.2f %7.2f  %s\n", name.c_str(), faces,
                topo.num_faces(), kept, dropped, cones, sol.iterations, sol.max_residual, sol.lu_fallbacks,
                sol.merit_steps, t_load, t_feat, t_field, t_rsp,
                sol.converged ? (sol.merit_steps > 0 ? "converged (merit fallback)" : "converged") : "NOT CONVERGED");
  } catch (const std::exception& ex) {
    if (stage == "rsp") t_rsp = 0;
    std::printf("%-22s %6d %6s %5d/%-5d %5d FAILED in %s: %s (load %.2fs features %.2fs field %.2fs)\n", name.c_str(),
                faces, "-", kept, dropped, cones, stage.c_str(), ex.what(), t_load, t_feat, t_field);
  }
  std::fflush(stdout);
}

std::vector<std::string> default_meshes() {
  std::vector<std::string> paths;
  for (const std::string& dir : {std::string(RSP_SHARED_DATA_DIR), std::string(RSP_SHARED_DATA_DIR) + "/mambo"}) {
    if (!std::filesystem::is_directory(dir)) continue;
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string ext = entry.path().extension().string();
      if (entry.is_regular_file() && (ext == ".obj" || ext == ".off")) found.push_back(entry.path().string());
    }
    std::sort(found.begin(), found.end());
    paths.insert(paths.end(), found.begin(), found.end());
  }
  return paths;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags;
  bool header = true;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-features") flags.no_features = true;
    else if (a == "--no-header") header = false;
    else if (a == "--verbose") flags.verbose = true;
    else if (a == "--authors-only") flags.authors_only = true;
    else if (a == "--max-iterations" && i + 1 < argc) flags.max_iterations = std::stoi(argv[++i]);
    else if (a == "--help" || a == "-h") {
      std::printf("usage: rsp_census [--no-features] [--authors-only] [--max-iterations N] [--no-header] [--verbose] "
                  "[mesh ...]\n");
      return 0;
    } else paths.push_back(a);
  }
  if (paths.empty()) paths = default_meshes();
  if (header)
    std::printf("%-22s %6s %6s %11s %5s %4s %9s %3s %4s %6s %6s %6s %7s  %s\n", "mesh", "faces", "F_ref", "kept/drop",
                "cones", "its", "max|G|", "LU", "mrt", "t_load", "t_feat", "t_fld", "t_rsp", "status");
  for (const std::string& p : paths) census(p, flags);
  return 0;
}
