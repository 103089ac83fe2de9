// Convergence census of features -> frame_field -> rsp with default options (issues 3 and 8): per mesh
// faces, sharp edges kept / dropped by the noise filter, cones, Newton iterations, final max|G|, LU
// fallbacks, steps taken by the merit line search fallback, time per stage and the status.
// Usage:
//   rsp_census [--no-features] [--authors-only] [--max-iterations N] [--no-header] [--verbose]
//              [--markdown] [--diagnose] [--sectors] [mesh ...]
//   --markdown: one Markdown table row per mesh (rsp time in seconds)
//   --diagnose: on failure, the worst rows with the feature sectors (angle/faces[fixed]) at their vertices
//   --sectors: only print the smallest sectors between constrained edges (no solve)
//   --expansion: RspOptions::step_expansion = true (step expansion in the authors' rule)
//   --inertia: RspOptions::inertia_correction = true (inertia test of every Newton step from the first iteration)
//   --no-inertia-fallback: RspOptions::inertia_fallback = false (the merit fallback without its inertia-tested
//     escalation: the solver of session 4)
//   --no-early-stop: RspOptions::stall_stop_iterations = 0 (run to max_iterations however slow the progress)
//   --no-inertia: RspOptions::inertia_correction = false
//   --no-restart: RspOptions::inertia_restart = false (no inertia-corrected restart after a failed solve: the
//     default solver of session 5, a baseline in the same binary)
//   --brief: one line per mesh: its, attempts (its of a failed first attempt), max|G|, rsp CPU s, status,
//     a digest of the solution (sum of |u| + |v| + |theta| and max|x|, to compare two solvers) and the globalization
//   --session4: the solver of session 4 (inertia_correction, inertia_fallback, second_order_correction and
//     full_dual_step off, no early stop): a baseline in the same binary
//   --proximal X, --dual-reg X: RspOptions::proximal / dual_regularization = X
//   --restart-dual-reg X, --no-early-restart: RspOptions::restart_dual_regularization = X / early_restart = false
//   --remesh-on N: FeaturesOptions::remesh = on with remesh_faces = N (diagnostics: a differently refined input)
//   --session6: restart_dual_regularization = 0 and early_restart = false (the session-6 restart: a baseline in
//     the same binary)
//   --random-start SEED: u, v uniform in [-1, 1] (std::mt19937(SEED)), theta = 0 (paper 6.2 / Fig. 21 start)
//   --no-pin-odd-cones, --cusp-angle DEG, --flip-obtuse DEG, --cusp-branch: RspOptions::pin_odd_cones =
//     false, FeaturesOptions::cusp_angle_deg / flip_obtuse_angle_deg / cusp_drop_branch = true (diagnostics)
//   --write-features DIR: writes DIR/<mesh>.features.obj (stages::write_feature_obj)
//   A mesh with several connected components gives one row per component ("name#k"), each
//   normalized on its own as the pipeline runs them. rsp times are CPU seconds of the solve.
//     default meshes: every .obj / .off in the shared mesh folder and its mambo/ sub-folder
//   --no-features: sharp-edge detection off (gauge-singular case on closed meshes, issue 8)
//   --authors-only: the authors' step rule without the merit fallback (RspOptions::merit_fallback)
// Invalid inputs (e.g. cow.obj, non-manifold) are reported with the load error and the census goes on.
// Run one mesh per process under `timeout` for a per-mesh time limit (scripts in the rsp note).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/load/load_stage.h"
#include "stages/rsp/rsp_integrability.h"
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
  bool markdown = false;      // one Markdown table row per mesh
  bool sectors_only = false;  // print the smallest feature sectors and skip the solve
  bool diagnose = false;      // on failure: the worst rows and the feature corners near them
  bool no_pin = false;        // RspOptions::pin_odd_cones = false (diagnostics)
  bool expansion = false;     // RspOptions::step_expansion = true
  bool inertia = false;       // RspOptions::inertia_correction = true
  bool no_inertia_fallback = false;  // RspOptions::inertia_fallback = false
  bool no_early_stop = false;        // RspOptions::stall_stop_iterations = 0
  bool no_inertia = false;           // RspOptions::inertia_correction = false
  bool session4 = false;             // the session-4 solver (see the header)
  bool no_restart = false;           // RspOptions::inertia_restart = false
  bool brief = false;                // one line per mesh with a solution digest
  int random_start = -1;             // >= 0: random u, v start with this seed
  double proximal = -1;              // >= 0: RspOptions::proximal
  double dual_reg = -1;              // >= 0: RspOptions::dual_regularization
  double restart_dual_reg = -1;      // >= 0: RspOptions::restart_dual_regularization
  bool no_early_restart = false;     // RspOptions::early_restart = false
  int remesh_faces = 0;              // > 0: FeaturesOptions::remesh = on with this many faces
  double cusp_angle = -1;     // >= 0: FeaturesOptions::cusp_angle_deg
  double flip_obtuse = -1;    // >= 0: FeaturesOptions::flip_obtuse_angle_deg
  bool cusp_branch = false;   // FeaturesOptions::cusp_drop_branch = true
  std::string write_features; // directory: write <mesh>.features.obj (stages::write_feature_obj)
};

// Sectors of a feature vertex: runs of consecutive faces around v between constrained edges, as
// "angle in degrees / faces [fixed faces]".
std::string sectors(const core::HalfedgeMesh& topo, const core::Geometry& geom, const stages::FeatureMesh& fm,
                    const stages::FrameField& field, int v) {
  const std::vector<int> ring = topo.vertex_corners(v);
  const int n = static_cast<int>(ring.size());
  int start = 0;  // first corner after a constrained edge (incoming halfedge of the previous corner)
  for (int k = 0; k < n; ++k)
    if (fm.edge_constrained[topo.edge(core::HalfedgeMesh::prev(ring[(k + n - 1) % n]))] || topo.is_boundary_vertex(v)) {
      start = topo.is_boundary_vertex(v) ? 0 : k;
      break;
    }
  std::string out;
  double angle = 0;
  int faces = 0, fixed = 0;
  char buf[64];
  for (int j = 0; j < n; ++j) {
    const int h = ring[(start + j) % n];
    angle += geom.corner_angle[h];
    ++faces;
    fixed += field.face_fixed[h / 3];
    const int e_in = topo.edge(core::HalfedgeMesh::prev(h));
    if (j == n - 1 || fm.edge_constrained[e_in]) {
      std::snprintf(buf, sizeof buf, " %.1f/%d[%d]", angle * 180 / M_PI, faces, fixed);
      out += buf;
      angle = 0, faces = 0, fixed = 0;
    }
  }
  return out;
}

// Smallest sector angles (degrees) at feature vertices, ascending (the first few).
std::string small_sectors(const core::HalfedgeMesh& topo, const core::Geometry& geom, const stages::FeatureMesh& fm) {
  std::vector<std::pair<double, int>> all;
  const int nv = topo.num_vertices();
  std::vector<char> on_curve(nv, 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (fm.edge_constrained[e]) on_curve[topo.from(topo.edge_h0(e))] = on_curve[topo.to(topo.edge_h0(e))] = 1;
  for (int v = 0; v < nv; ++v) {
    if (!on_curve[v]) continue;
    const std::vector<int> ring = topo.vertex_corners(v);
    const int n = static_cast<int>(ring.size());
    int start = -1;
    for (int k = 0; k < n && start < 0; ++k)
      if (fm.edge_constrained[topo.edge(core::HalfedgeMesh::prev(ring[(k + n - 1) % n]))]) start = k;
    if (topo.is_boundary_vertex(v)) start = 0;
    if (start < 0) continue;
    double angle = 0;
    for (int j = 0; j < n; ++j) {
      const int h = ring[(start + j) % n];
      angle += geom.corner_angle[h];
      if (j == n - 1 || fm.edge_constrained[topo.edge(core::HalfedgeMesh::prev(h))]) {
        all.push_back({angle * 180 / M_PI, v});
        angle = 0;
      }
    }
  }
  std::sort(all.begin(), all.end());
  std::string out;
  char buf[48];
  int below = 0;
  for (const auto& a : all) below += a.first < 45.0;
  std::snprintf(buf, sizeof buf, "%d sectors < 45 deg:", below);
  out = buf;
  for (size_t k = 0; k < std::min<size_t>(6, all.size()); ++k) {
    std::snprintf(buf, sizeof buf, " %.1f@v%d", all[k].first, all[k].second);
    out += buf;
  }
  return out;
}

void diagnose(const core::HalfedgeMesh& topo, const core::Geometry& geom, const stages::FeatureMesh& fm,
              const stages::FrameField& field, const stages::RspOptions& ro, const stages::RspSolution& sol) {
  const std::vector<int> rows = stages::rsp_residual_edges(topo, fm.edge_constrained, ro.boundary_mode);
  const stages::IntegrabilitySystem sys(topo, geom, field, rows);
  Eigen::VectorXd x(sys.num_variables());
  const int nv = topo.num_vertices();
  for (int i = 0; i < nv; ++i) x[i] = sol.u[i], x[nv + i] = sol.v[i];
  for (int f = 0; f < topo.num_faces(); ++f) x[2 * nv + f] = sol.theta[f];
  Eigen::VectorXd g;
  sys.residual(x, g);
  std::vector<int> order(rows.size());
  for (size_t r = 0; r < order.size(); ++r) order[r] = static_cast<int>(r);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(g[a]) > std::abs(g[b]); });
  std::vector<char> corner(nv, 0), on_curve(nv, 0);
  for (int c : fm.feature_corners) corner[c] = 1;
  for (int e = 0; e < topo.num_edges(); ++e)
    if (fm.edge_constrained[e]) on_curve[topo.from(topo.edge_h0(e))] = on_curve[topo.to(topo.edge_h0(e))] = 1;
  std::printf("  diagnosis: %s\n  %s\n", sol.failure.c_str(), small_sectors(topo, geom, fm).c_str());
  std::vector<char> shown(nv, 0);
  for (int k = 0; k < std::min<int>(8, static_cast<int>(order.size())); ++k) {
    const int r = order[k], e = rows[r], h0 = topo.edge_h0(e);
    std::printf("  row %d edge %d |G| %.2e  faces %s/%s\n", k, e, std::abs(g[r]),
                field.face_fixed[h0 / 3] ? "fixed" : "free",
                topo.edge_h1(e) >= 0 ? (field.face_fixed[topo.edge_h1(e) / 3] ? "fixed" : "free") : "-");
    // vertices of the two faces and their one-ring neighbours on curves
    std::vector<int> verts;
    for (int h : {h0, topo.edge_h1(e)}) {
      if (h < 0) continue;
      for (int c = 0; c < 3; ++c) verts.push_back(topo.from(3 * (h / 3) + c));
    }
    std::sort(verts.begin(), verts.end());
    verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
    for (int v : verts) {
      int nfix = 0;
      const int deg = topo.vertex_degree_faces(v);
      for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c) nfix += field.face_fixed[*c / 3];
      std::printf("    v%-6d %s%s index %+.2f odd %d  ring %d faces (%d fixed)  u %+.3f v %+.3f%s\n", v,
                  corner[v] ? "CORNER " : "", on_curve[v] ? "curve" : "free", field.vertex_index[v],
                  field.vertex_odd_cone[v], deg, nfix, sol.u[v], sol.v[v],
                  on_curve[v] ? ("  sectors" + sectors(topo, geom, fm, field, v)).c_str() : "");
    }
  }
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// Globalization used by a solve (RspSolution::merit_steps and the per-iteration log).
std::string fallback_name(const stages::RspSolution& sol) {
  if (sol.merit_steps == 0) return "none";
  double max_extra = 0;
  for (const auto& it : sol.log) max_extra = std::max(max_extra, it.extra_proximal);
  char buf[96];
  char inertia[48] = "";
  if (sol.inertia_corrections > 0) std::snprintf(inertia, sizeof inertia, " (%d inertia-tested)", sol.inertia_corrections);
  std::snprintf(buf, sizeof buf, "merit LS %d steps%s%s", sol.merit_steps, inertia, max_extra > 0 ? " + proximal increase" : "");
  return buf;
}

// The connected components of a loaded mesh, each normalized on its own (as the pipeline runs them).
std::vector<core::Mesh> split_components(const core::Mesh& mesh) {
  const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const std::vector<int>& comp = topo.face_component();
  int nc = 0;
  for (int c : comp) nc = std::max(nc, c + 1);
  if (nc <= 1) return {mesh};
  std::vector<core::Mesh> out(nc);
  for (int c = 0; c < nc; ++c) {
    std::vector<int> vid(mesh.num_vertices(), -1);
    std::vector<int> faces;
    for (int f = 0; f < mesh.num_faces(); ++f)
      if (comp[f] == c) faces.push_back(f);
    int nv = 0;
    for (int f : faces)
      for (int k = 0; k < 3; ++k)
        if (vid[mesh.triangles(f, k)] < 0) vid[mesh.triangles(f, k)] = nv++;
    out[c].vertices.resize(nv, 3);
    out[c].triangles.resize(static_cast<int>(faces.size()), 3);
    for (int v = 0; v < mesh.num_vertices(); ++v)
      if (vid[v] >= 0) out[c].vertices.row(vid[v]) = mesh.vertices.row(v);
    for (int i = 0; i < static_cast<int>(faces.size()); ++i)
      for (int k = 0; k < 3; ++k) out[c].triangles(i, k) = vid[mesh.triangles(faces[i], k)];
    core::normalize_area(out[c]);
  }
  return out;
}

void census_mesh(const std::string& name, const core::Mesh& mesh, double t_load, const Flags& flags);

void census(const std::string& path, const Flags& flags) {
  const std::string name = std::filesystem::path(path).filename().string();
  try {
    auto t0 = Clock::now();
    const stages::LoadResult loaded = stages::load_mesh(path);
    const double t_load = since(t0);
    const std::vector<core::Mesh> parts = split_components(loaded.mesh);
    for (size_t k = 0; k < parts.size(); ++k)
      census_mesh(parts.size() == 1 ? name : name + "#" + std::to_string(k), parts[k], t_load, flags);
  } catch (const std::exception& ex) {
    std::printf("%-22s FAILED in load: %s\n", name.c_str(), ex.what());
  }
}

void census_mesh(const std::string& name, const core::Mesh& mesh, double t_load, const Flags& flags) {
  double t_feat = 0, t_field = 0, t_rsp = 0, cpu_rsp = 0;
  std::string stage = "features";
  int faces = mesh.num_faces(), kept = 0, dropped = 0, cones = 0;
  try {
    auto t0 = Clock::now();
    stages::FeaturesOptions fo;
    if (flags.no_features) fo.sharp_angle_deg = 180.0;
    if (flags.cusp_angle >= 0) fo.cusp_angle_deg = flags.cusp_angle;
    if (flags.flip_obtuse >= 0) fo.flip_obtuse_angle_deg = flags.flip_obtuse;
    if (flags.cusp_branch) fo.cusp_drop_branch = true;
    if (flags.remesh_faces > 0) fo.remesh = stages::FeaturesRemesh::on, fo.remesh_faces = flags.remesh_faces;
    stages::FeaturesReport frep;
    t0 = Clock::now();
    const stages::FeatureMesh fm = stages::detect_features(mesh, fo, &frep);
    t_feat = since(t0);
    if (!flags.write_features.empty())
      stages::write_feature_obj(flags.write_features + "/" + name + ".features.obj", fm);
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
    if (flags.sectors_only) {
      std::printf("%-22s %s\n", name.c_str(), small_sectors(topo, geom, fm).c_str());
      return;
    }
    stages::RspOptions ro;
    ro.verbose = flags.verbose;
    ro.merit_fallback = !flags.authors_only;
    if (flags.no_pin) ro.pin_odd_cones = false;
    if (flags.expansion) ro.step_expansion = true;
    if (flags.inertia) ro.inertia_correction = true;
    if (flags.no_inertia_fallback) ro.inertia_fallback = false;
    if (flags.no_early_stop) ro.stall_stop_iterations = 0;
    if (flags.no_inertia) ro.inertia_correction = false;
    if (flags.no_restart) ro.inertia_restart = false;
    if (flags.proximal >= 0) ro.proximal = flags.proximal;
    if (flags.dual_reg >= 0) ro.dual_regularization = flags.dual_reg;
    if (flags.restart_dual_reg >= 0) ro.restart_dual_regularization = flags.restart_dual_reg;
    if (flags.no_early_restart) ro.early_restart = false;
    if (flags.session4) {
      ro.inertia_correction = ro.inertia_fallback = ro.second_order_correction = ro.full_dual_step = false;
      ro.inertia_restart = false;
      ro.stall_stop_iterations = 0;
    }
    std::vector<double> x0;
    if (flags.random_start >= 0) {
      std::mt19937 rng(static_cast<unsigned>(flags.random_start));
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      x0.assign(2 * topo.num_vertices() + topo.num_faces(), 0.0);
      for (int k = 0; k < 2 * topo.num_vertices(); ++k) x0[k] = unit(rng);
    }
    ro.throw_on_failure = !(flags.diagnose || flags.brief);
    if (flags.max_iterations > 0) ro.max_iterations = flags.max_iterations;
    t0 = Clock::now();
    const double c0 = cpu_seconds();
    const stages::RspSolution sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, ro, {}, x0);
    t_rsp = since(t0);
    cpu_rsp = cpu_seconds() - c0;
    if (flags.brief) {
      double sum = 0, mx = 0;
      for (const auto* vec : {&sol.u, &sol.v, &sol.theta})
        for (double x : *vec) sum += std::abs(x), mx = std::max(mx, std::abs(x));
      char first[64] = "";
      if (sol.attempts > 1) std::snprintf(first, sizeof first, " (attempt 1: %d its, %.2f s)", sol.first_attempt_iterations,
                                          sol.first_attempt_seconds);
      std::printf("%-18s its %3d attempts %d%s max|G| %.2e rsp_cpu %.2f %s digest %.12e %.12e | %s%s%s\n", name.c_str(),
                  sol.iterations, sol.attempts, first, sol.max_residual, cpu_rsp,
                  sol.converged ? "converged" : "NOT_CONVERGED", sum, mx, sol.globalization.c_str(),
                  sol.converged ? "" : " | ", sol.converged ? "" : sol.failure.c_str());
      std::fflush(stdout);
      return;
    }
    if (flags.markdown) {
      std::printf("| %s | %d | %d / %d (%d cusp) | %d | %d | %d | %.2e | %s | %.2f | %s |\n", name.c_str(), faces, kept,
                  dropped, frep.num_cusp_edges_dropped, frep.num_cap_flips, cones, sol.iterations, sol.max_residual,
                  fallback_name(sol).c_str(), cpu_rsp, sol.converged ? "converged" : "NOT CONVERGED");
      if (!sol.converged && flags.diagnose) diagnose(topo, geom, fm, field, ro, sol);
      std::fflush(stdout);
      return;
    }
    std::printf("%-22s %6d %6d %5d/%-5d %5d %4d %9.2e %3d %4d %6.2f %6.2f %6.2f %7.2f  %s\n", name.c_str(), faces,
                topo.num_faces(), kept, dropped, cones, sol.iterations, sol.max_residual, sol.lu_fallbacks,
                sol.merit_steps, t_load, t_feat, t_field, t_rsp,
                sol.converged ? (sol.merit_steps > 0 ? "converged (merit fallback)" : "converged") : "NOT CONVERGED");
    if (!sol.converged && flags.diagnose) diagnose(topo, geom, fm, field, ro, sol);
  } catch (const std::exception& ex) {
    if (stage == "rsp") t_rsp = 0;
    if (flags.markdown)
      std::printf("| %s | %d | %d / %d | - | %d | - | - | - | - | FAILED in %s: %s |\n", name.c_str(), faces, kept, dropped,
                  cones, stage.c_str(), ex.what());
    else std::printf("%-22s %6d %6s %5d/%-5d %5d FAILED in %s: %s (load %.2fs features %.2fs field %.2fs)\n", name.c_str(),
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
    else if (a == "--diagnose") flags.diagnose = true;
    else if (a == "--no-pin-odd-cones") flags.no_pin = true;
    else if (a == "--expansion") flags.expansion = true;
    else if (a == "--inertia") flags.inertia = true;
    else if (a == "--no-inertia-fallback") flags.no_inertia_fallback = true;
    else if (a == "--no-early-stop") flags.no_early_stop = true;
    else if (a == "--no-inertia") flags.no_inertia = true;
    else if (a == "--session4") flags.session4 = true;
    else if (a == "--no-restart") flags.no_restart = true;
    else if (a == "--brief") flags.brief = true;
    else if (a == "--random-start" && i + 1 < argc) flags.random_start = std::stoi(argv[++i]);
    else if (a == "--proximal" && i + 1 < argc) flags.proximal = std::stod(argv[++i]);
    else if (a == "--dual-reg" && i + 1 < argc) flags.dual_reg = std::stod(argv[++i]);
    else if (a == "--restart-dual-reg" && i + 1 < argc) flags.restart_dual_reg = std::stod(argv[++i]);
    else if (a == "--no-early-restart") flags.no_early_restart = true;
    else if (a == "--remesh-on" && i + 1 < argc) flags.remesh_faces = std::stoi(argv[++i]);
    else if (a == "--session6") flags.restart_dual_reg = 0, flags.no_early_restart = true;
    else if (a == "--cusp-angle" && i + 1 < argc) flags.cusp_angle = std::stod(argv[++i]);
    else if (a == "--flip-obtuse" && i + 1 < argc) flags.flip_obtuse = std::stod(argv[++i]);
    else if (a == "--cusp-branch") flags.cusp_branch = true;
    else if (a == "--write-features" && i + 1 < argc) flags.write_features = argv[++i];
    else if (a == "--sectors") flags.sectors_only = true;
    else if (a == "--markdown") flags.markdown = true;
    else if (a == "--max-iterations" && i + 1 < argc) flags.max_iterations = std::stoi(argv[++i]);
    else if (a == "--help" || a == "-h") {
      std::printf("usage: rsp_census [--no-features] [--authors-only] [--max-iterations N] [--no-header] [--verbose]\n"
                  "                  [--markdown] [--diagnose] [--sectors] [--no-pin-odd-cones] [--expansion] [--inertia]\n"
                  "                  [--no-inertia-fallback] [--no-early-stop] [--random-start SEED]\n"
                  "                  [--no-inertia] [--session4] [--no-restart] [--brief]\n"
                  "                  [--cusp-angle DEG]\n"
                  "                  [--flip-obtuse DEG] [--cusp-branch] [--write-features DIR] [mesh ...]\n"
                  "  default meshes: every .obj/.off in the shared mesh folder and its mambo/ sub-folder\n");
      return 0;
    } else paths.push_back(a);
  }
  if (paths.empty()) paths = default_meshes();
  if (header && flags.markdown)
    std::printf("| mesh | faces | sharp edges kept / dropped (cusp edges unflagged) | cap flips | cones | Newton its | "
                "max|G| | fallback | rsp CPU s | status |\n|---|---|---|---|---|---|---|---|---|---|\n");
  else if (header)
    std::printf("%-22s %6s %6s %11s %5s %4s %9s %3s %4s %6s %6s %6s %7s  %s\n", "mesh", "faces", "F_ref", "kept/drop",
                "cones", "its", "max|G|", "LU", "mrt", "t_load", "t_feat", "t_fld", "t_rsp", "status");
  for (const std::string& p : paths) census(p, flags);
  return 0;
}
