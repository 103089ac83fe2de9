// Flip census of the full chain features -> frame_field -> rsp -> cut -> integrate with default
// options (issue 4): per mesh the flipped / degenerate uv triangles (exact predicate), non-orthogonality,
// seam / alignment residuals and the time per stage. Usage:
//   rsp_param_census [--save DIR | --load DIR] [--detail] [mesh ...]
//     (paths; default: spot, fandisk and every shared mambo model)
//   --save DIR: write the rsp solution (u, v, theta) to DIR/<mesh>.rsp; --load DIR: read it instead of
//   solving (fast re-runs of cut + integrate); --detail: classify the flipped triangles;
//   --min-weight W: IntegrateOptions::min_edge_weight; --face-fit: IntegrateEnergy::face_fit;
//   --no-align: no alignment constraints (diagnosis of flips next to features);
//   --no-reweight: IntegrateOptions::flip_reweight_rounds = 0. Columns lsflip (folds of the plain least-squares map, before flip
//   reweighting) and everr (relative edge-vector error against the mu's).
// A stage that throws is reported in the row and the census goes on.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "benchmarks/census_io.h"
#include "benchmarks/census_meshes.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/integrate/integrate.h"
#include "stages/integrate/param_report.h"
#include "stages/rsp/rsp_solver.h"

namespace {

using namespace rsp;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string g_save, g_load;
bool g_detail = false;
stages::IntegrateOptions g_integrate;

using bench::read_vec;
using bench::write_vec;

// Flipped triangles by neighbourhood: touching a cone, a cut edge, a constrained edge, a clamped
// (non-Delaunay) edge weight.
void flip_detail(const core::HalfedgeMesh& topo, const core::Geometry& geom, const stages::FrameField& field,
                 const std::vector<char>& constrained, const stages::CutGraph& cut, const stages::Parameterization& p) {
  const std::vector<int> orient = stages::uv_orientations(p, topo.num_faces());
  std::vector<char> cone(topo.num_vertices(), 0);
  for (int v : field.cones) cone[v] = 1;
  for (int v : field.boundary_cones) cone[v] = 1;
  int n = 0, at_cone = 0, near_cone = 0, at_cut = 0, at_feature = 0, at_clamped = 0;
  int target_inverted = 0, flipped_target_inverted = 0;  // rsp targets mu: triangle (0, mu_0, -mu_2) cw
  for (int f = 0; f < topo.num_faces(); ++f) {
    const Eigen::Vector2d& m0 = p.target_edge_vector[3 * f];
    const Eigen::Vector2d& m2 = p.target_edge_vector[3 * f + 2];
    const bool inverted = m0.x() * (-m2.y()) - m0.y() * (-m2.x()) < 0;
    target_inverted += inverted;
    if (orient[f] >= 0) continue;
    flipped_target_inverted += inverted;
    ++n;
    bool c0 = false, c1 = false, cu = false, fe = false, cl = false;
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * f + k, v = topo.from(h), e = topo.edge(h);
      c0 |= cone[v] != 0;
      for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c)
        c1 |= cone[topo.to(*c)] != 0;
      cu |= cut.vertex_cut_degree[v] > 0;
      fe |= !constrained.empty() && constrained[e];
      const int t = topo.twin(h);
      cl |= geom.halfedge_cot_weight[h] + (t >= 0 ? geom.halfedge_cot_weight[t] : 0.0) < 1e-5;
    }
    at_cone += c0;
    near_cone += c1 && !c0;
    at_cut += cu;
    at_feature += fe;
    at_clamped += cl;
  }
  std::printf("    flips %d: with a cone vertex %d, one ring further %d, with a cut vertex %d, with a "
              "constrained edge %d, with a clamped edge weight %d; rsp target triangles inverted %d "
              "(of them flipped in uv %d)\n",
              n, at_cone, near_cone, at_cut, at_feature, at_clamped, target_inverted, flipped_target_inverted);
  // Shape and per-face target of the flipped triangles: max angle > 120 deg (obtuse), min angle < 10
  // deg (sliver), a negative halfedge cotan weight, and the face target of the cotan energy
  // G_f = (1/A) sum_h w_h mu_h e_h^T (RSP_MATH 6.3: sum_h w_h |J e_h - mu_h|^2 = A |J - G_f|^2 + c)
  // inverted, or the least-squares fit of mu on the three edges inverted; mu closure |sum mu| / |mu|.
  int obtuse = 0, sliver = 0, negw = 0, g_inv = 0, ls_inv = 0, g_inv_all = 0, ls_inv_all = 0;
  double closure_flipped = 0, closure_all = 0;
  for (int f = 0; f < topo.num_faces(); ++f) {
    const double l01 = geom.halfedge_length[3 * f], l20 = geom.halfedge_length[3 * f + 2];
    const double a0 = geom.corner_angle[3 * f];
    const Eigen::Vector2d p1(l01, 0.0), p2(l20 * std::cos(a0), l20 * std::sin(a0));
    const Eigen::Vector2d e[3] = {p1, p2 - p1, -p2};
    Eigen::Matrix2d g = Eigen::Matrix2d::Zero(), mue = Eigen::Matrix2d::Zero(), ee = Eigen::Matrix2d::Zero();
    Eigen::Vector2d closure = Eigen::Vector2d::Zero();
    double mu_len = 0, amax = 0, amin = 10;
    bool neg = false;
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * f + k;
      const Eigen::Vector2d& m = p.target_edge_vector[h];
      g += geom.halfedge_cot_weight[h] * m * e[k].transpose();
      mue += m * e[k].transpose();
      ee += e[k] * e[k].transpose();
      closure += m;
      mu_len += m.norm() / 3;
      neg |= geom.halfedge_cot_weight[h] < 0;
      amax = std::max(amax, geom.corner_angle[h]);
      amin = std::min(amin, geom.corner_angle[h]);
    }
    const bool gi = g.determinant() < 0, li = (mue * ee.inverse()).determinant() < 0;
    g_inv_all += gi;
    ls_inv_all += li;
    closure_all += closure.norm() / mu_len;
    if (orient[f] >= 0) continue;
    obtuse += amax > 120 * M_PI / 180;
    sliver += amin < 10 * M_PI / 180;
    negw += neg;
    g_inv += gi;
    ls_inv += li;
    closure_flipped += closure.norm() / mu_len;
  }
  if (std::getenv("RSP_CENSUS_LIST")) {  // one line per flipped face
    double mean_area = 0;
    for (double a : geom.face_area) mean_area += a / topo.num_faces();
    for (int f = 0; f < topo.num_faces(); ++f) {
      if (orient[f] >= 0) continue;
      Eigen::Vector2d closure = Eigen::Vector2d::Zero();
      double mu_len = 0, amin = 10, amax = 0;
      for (int k = 0; k < 3; ++k) {
        closure += p.target_edge_vector[3 * f + k];
        mu_len += p.target_edge_vector[3 * f + k].norm() / 3;
        amin = std::min(amin, geom.corner_angle[3 * f + k]);
        amax = std::max(amax, geom.corner_angle[3 * f + k]);
      }
      std::printf("      face %d verts %d %d %d  closure %.3f  area/mean %.2f  angles %.0f..%.0f  cut deg %d %d %d  "
                  "feat %d %d %d\n",
                  f, topo.from(3 * f), topo.from(3 * f + 1), topo.from(3 * f + 2), closure.norm() / mu_len,
                  geom.face_area[f] / mean_area, amin * 180 / M_PI, amax * 180 / M_PI,
                  cut.vertex_cut_degree[topo.from(3 * f)], cut.vertex_cut_degree[topo.from(3 * f + 1)],
                  cut.vertex_cut_degree[topo.from(3 * f + 2)],
                  constrained.empty() ? 0 : constrained[topo.edge(3 * f)],
                  constrained.empty() ? 0 : constrained[topo.edge(3 * f + 1)],
                  constrained.empty() ? 0 : constrained[topo.edge(3 * f + 2)]);
    }
  }
  if (std::getenv("RSP_CENSUS_LIST") && !constrained.empty()) {
    // Constrained edges at a flipped face: angle of mu_h to its alignment axis, and the axis.
    std::vector<char> near_flip(topo.num_vertices(), 0);
    for (int f = 0; f < topo.num_faces(); ++f)
      if (orient[f] < 0)
        for (int k = 0; k < 3; ++k) near_flip[topo.from(3 * f + k)] = 1;
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int h = topo.edge_h0(e);
      if (!constrained[e] || !(near_flip[topo.from(h)] || near_flip[topo.to(h)]) || p.halfedge_axis[h] < 0) continue;
      const Eigen::Vector2d& m = p.target_edge_vector[h];
      const int ax = p.halfedge_axis[h];
      const Eigen::Vector2d d = p.corner_uv[core::HalfedgeMesh::next(h)] - p.corner_uv[h];
      std::printf("      feature edge %d (%d-%d) axis %c: mu %+.4f %+.4f (off-axis %.1f deg), uv edge %+.4f %+.4f\n", e,
                  topo.from(h), topo.to(h), ax == 0 ? 'u' : 'v', m.x(), m.y(),
                  std::atan2(std::abs(m[1 - ax]), std::abs(m[ax])) * 180 / M_PI, d.x(), d.y());
    }
  }
  std::printf("    flipped: obtuse (>120) %d, sliver (<10) %d, negative halfedge weight %d; cotan face target "
              "inverted %d (all faces %d), LS face target inverted %d (all faces %d); mean mu closure "
              "flipped %.2e, all %.2e\n",
              obtuse, sliver, negw, g_inv, g_inv_all, ls_inv, ls_inv_all, n ? closure_flipped / n : 0.0,
              closure_all / topo.num_faces());
}

void census(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  double t_feat = 0, t_field = 0, t_rsp = 0, t_cut = 0, t_int = 0;
  std::string stage = "load";
  try {
    core::Mesh mesh = core::read_mesh(path);
    core::normalize_area(mesh);
    stage = "features";
    auto t0 = Clock::now();
    const stages::FeatureMesh fm = stages::detect_features(mesh);
    t_feat = since(t0);
    stage = "frame_field";
    t0 = Clock::now();
    const stages::FrameField field = stages::compute_frame_field(fm);
    t_field = since(t0);
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
    stage = "rsp";
    t0 = Clock::now();
    stages::RspSolution sol;
    std::ifstream cached(g_load.empty() ? std::string() : g_load + "/" + name + ".rsp", std::ios::binary);
    if (cached && read_vec(cached, sol.u, topo.num_vertices()) && read_vec(cached, sol.v, topo.num_vertices()) &&
        read_vec(cached, sol.theta, topo.num_faces())) {
      sol.converged = true;  // as saved
    } else {
      if (!g_load.empty()) throw std::runtime_error("no usable cached solution in " + g_load);
      sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, stages::RspOptions{});
    }
    t_rsp = since(t0);
    if (!g_save.empty()) {
      std::ofstream out(g_save + "/" + name + ".rsp", std::ios::binary);
      write_vec(out, sol.u);
      write_vec(out, sol.v);
      write_vec(out, sol.theta);
    }
    stage = "cut";
    t0 = Clock::now();
    const stages::CutGraph cut = stages::build_cut_graph(topo, field);
    t_cut = since(t0);
    stage = "integrate";
    t0 = Clock::now();
    const stages::Parameterization p = stages::integrate_parameterization(topo, geom, field, fm.edge_constrained, cut,
                                                                          sol.u, sol.v, sol.theta, g_integrate);
    t_int = since(t0);
    const stages::ParamReport r = stages::compute_param_report(topo, geom, field, p, sol.u, sol.v, sol.theta);
    std::printf("%-12s %6d %5zu %3d%c %6d %6d %5d %7.4f %7.2f %7.2f %8.1e %8.1e %6.2f %6.2f %7.2f %6.3f %6.3f\n",
                name.c_str(), topo.num_faces(), field.cones.size() + field.boundary_cones.size(), sol.iterations,
                sol.converged ? ' ' : '!', r.flipped_triangles, p.flips_before_reweighting, r.degenerate_triangles,
                p.edge_vector_error, r.nonorthogonality_l2_deg,
                r.nonorthogonality_max_deg, r.seam_residual, r.alignment_residual, t_feat, t_field, t_rsp, t_cut,
                t_int);
    if (g_detail) flip_detail(topo, geom, field, fm.edge_constrained, cut, p);
  } catch (const std::exception& ex) {
    std::printf("%-12s FAILED in %s: %s (features %.2fs field %.2fs rsp %.2fs)\n", name.c_str(), stage.c_str(),
                ex.what(), t_feat, t_field, t_rsp);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--save" || a == "--load") && i + 1 < argc) {
      (a == "--save" ? g_save : g_load) = argv[++i];
    } else if (a == "--min-weight" && i + 1 < argc) {
      g_integrate.min_edge_weight = std::stod(argv[++i]);
    } else if (a == "--no-align") {
      g_integrate.align_constrained = false;
    } else if (a == "--no-reweight") {
      g_integrate.flip_reweight_rounds = 0;
    } else if (a == "--face-fit") {
      g_integrate.energy = stages::IntegrateEnergy::face_fit;
    } else if (a == "--detail") {
      g_detail = true;
    } else {
      paths.push_back(a);
    }
  }
  if (paths.empty()) {
    const std::string dir = RSP_SHARED_DATA_DIR;
    paths = rsp::bench::default_census_meshes(dir);
  }
  std::printf("%-12s %6s %5s %4s %6s %6s %5s %7s %7s %7s %8s %8s %6s %6s %7s %6s %6s\n", "mesh", "faces", "cones",
              "its", "flips", "lsflip", "degen", "everr", "orth_l2", "orthmax", "seam", "align", "t_feat", "t_fld", "t_rsp", "t_cut", "t_int");
  for (const std::string& p : paths) census(p);
  return 0;
}
