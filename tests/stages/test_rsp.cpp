// Tests of the rsp stage (issue 3; RSP_MATH 3-5, 9): derivatives, exact-map consistency,
// conformal limit, agreement with the numpy prototype, initialization independence, boundary modes.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <random>
#include <string>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/rsp/rsp_integrability.h"
#include "stages/rsp/rsp_objective.h"
#include "stages/rsp/rsp_solver.h"
#include "tests/stages/rsp_solution_distance.h"
#include "tests/support/rsp_test_meshes.h"

namespace rsp {
namespace {

using core::Vec3;
using Eigen::VectorXd;
using stages::FrameField;
using stages::IntegrabilitySystem;
using stages::RspOptions;
using stages::RspSolution;

struct RspCase {
  test::ChartMesh cm;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  FrameField field;
  std::vector<double> xi;
  std::vector<char> constrained;
};

// Builds topology, geometry and the BFS-labelled reference frame from per-face cross angles.
RspCase make_setup(test::ChartMesh cm, const std::function<double(const RspCase&, int)>& cross_angle,
                 bool constrain_boundary = false) {
  RspCase s;
  s.cm = std::move(cm);
  s.topo = core::HalfedgeMesh(s.cm.mesh.triangles, s.cm.mesh.num_vertices());
  s.geom = core::compute_geometry(s.cm.mesh, s.topo);
  s.xi.resize(s.topo.num_faces());
  for (int f = 0; f < s.topo.num_faces(); ++f) s.xi[f] = cross_angle(s, f);
  s.constrained.assign(s.topo.num_edges(), 0);
  if (constrain_boundary)
    for (int e = 0; e < s.topo.num_edges(); ++e) s.constrained[e] = s.topo.is_boundary_edge(e);
  s.field = stages::build_reference_frame(s.topo, s.geom, s.xi, s.constrained, 0);
  return s;
}

Vec3 vertex(const RspCase& s, int v) { return s.cm.mesh.vertices.row(v).transpose(); }

// Cube corner with a wavy cross field (test_consistency.py / test_solver.py setup_cube).
double cube_psi(const Vec3& c) { return 0.25 * std::sin(3 * c.x() + 2 * c.y() + c.z()); }
RspCase cube_setup(int n) {
  auto cm = test::cube_corner_mesh(n);
  const auto cc = test::circumcenters(cm.mesh);
  return make_setup(std::move(cm), [cc](const RspCase& s, int f) {
    const auto ax = test::cube_chart_axes(s.cm.face_chart[f]);
    return s.geom.angle_in_face(f, ax[0]) + cube_psi(cc[f]);
  });
}

// Spherified cube with the first cube-chart axis as cross field (test_sphere.py).
RspCase sphere_cube_setup(int n) {
  return make_setup(test::spherified_cube_mesh(n), [](const RspCase& s, int f) {
    return s.geom.angle_in_face(f, test::spherified_cube_axes(s.cm.face_chart[f])[0]);
  });
}

// The residual with the paper's PRINTED signs of Eq. 17 (+cos, +sin v-terms): kept only here, as a
// regression guard showing it is NOT consistent with exact rectangular maps (RSP_MATH 3.2, 9.1).
VectorXd printed_sign_residual(const RspCase& s, const VectorXd& x) {
  const int nv = s.topo.num_vertices();
  auto P = [&](int h) {
    const int f = h / 3, hn = core::HalfedgeMesh::next(h), hp = core::HalfedgeMesh::prev(h);
    const int i = s.topo.from(h), j = s.topo.to(h), k = s.topo.opposite_vertex(h);
    const double Vi = s.field.corner_sign[h] * x[nv + i], Vj = s.field.corner_sign[hn] * x[nv + j];
    const double Vk = s.field.corner_sign[hp] * x[nv + k];
    const double eta = s.field.face_angle[f] + x[2 * nv + f] - s.geom.halfedge_angle[h];
    const double Z = s.geom.corner_cot[hn] * (Vk - Vi) + s.geom.corner_cot[h] * (Vk - Vj);
    return s.geom.halfedge_cot_weight[h] * ((x[j] - x[i]) + std::cos(2 * eta) * (Vj - Vi) + std::sin(2 * eta) * Z);
  };
  std::vector<double> g;
  for (int e = 0; e < s.topo.num_edges(); ++e) {
    if (s.topo.is_boundary_edge(e)) continue;
    const int h0 = s.topo.edge_h0(e), h1 = s.topo.edge_h1(e);
    g.push_back(P(h0) - P(h1) + x[2 * nv + h0 / 3] - x[2 * nv + h1 / 3] - s.field.edge_omega0[e]);
  }
  return Eigen::Map<VectorXd>(g.data(), g.size());
}

double max_abs(const VectorXd& a) { return a.cwiseAbs().maxCoeff(); }

// ---------------------------------------------------------------------------------------------
TEST(RspIntegrability, JacobianAndHessianMatchFiniteDifferences) {
  const RspCase s = cube_setup(4);
  for (const bool one_sided : {false, true}) {
    const auto mode = one_sided ? stages::RspBoundaryMode::one_sided : stages::RspBoundaryMode::aligned;
    const IntegrabilitySystem sys(s.topo, s.geom, s.field, stages::rsp_residual_edges(s.topo, s.constrained, mode));
    const int n = sys.num_variables();
    std::mt19937 rng(7);
    std::normal_distribution<double> nd;
    VectorXd x(n), d(n), lam(sys.num_rows());
    for (int k = 0; k < n; ++k) x[k] = 0.3 * nd(rng), d[k] = nd(rng);
    for (int k = 0; k < lam.size(); ++k) lam[k] = nd(rng);
    const double eps = 1e-6;
    VectorXd gp, gm;
    sys.residual(x + eps * d, gp);
    sys.residual(x - eps * d, gm);
    const VectorXd fd = (gp - gm) / (2 * eps);
    const VectorXd jd = sys.jacobian(x) * d;
    const double rel_j = (jd - fd).norm() / fd.norm();
    const VectorXd fdh = (sys.jacobian(x + eps * d).transpose() * lam - sys.jacobian(x - eps * d).transpose() * lam) / (2 * eps);
    const VectorXd hd = sys.lagrangian_hessian(x, lam) * d;
    const double rel_h = (hd - fdh).norm() / fdh.norm();
    EXPECT_LT(rel_j, 1e-6) << "one_sided=" << one_sided;
    EXPECT_LT(rel_h, 1e-6) << "one_sided=" << one_sided;
    EXPECT_GT(fd.norm(), 1.0);
    EXPECT_GT(fdh.norm(), 1.0);
    // evaluate() and residual() agree; rows: interior edges (+ boundary edges when one-sided)
    VectorXd g1, g2;
    std::vector<double> vals;
    sys.residual(x, g1);
    sys.evaluate(x, g2, vals);
    EXPECT_LT((g1 - g2).cwiseAbs().maxCoeff(), 1e-15);
    int interior = 0, boundary = 0;
    for (int e = 0; e < s.topo.num_edges(); ++e) (s.topo.is_boundary_edge(e) ? boundary : interior)++;
    EXPECT_EQ(sys.num_rows(), interior + (one_sided ? boundary : 0));
    // constant u is in ker J (RSP_MATH 5.3)
    VectorXd one_u = VectorXd::Zero(n);
    one_u.head(s.topo.num_vertices()).setOnes();
    EXPECT_LT(max_abs(sys.jacobian(x) * one_u), 1e-12);
  }
}

TEST(RspObjective, GradientAndHessianMatchFiniteDifferences) {
  const RspCase s = cube_setup(3);
  RspOptions o;
  o.distortion_weight = 0.3;
  o.alignment = 0.7;
  o.curvature = 0.2;
  o.chebyshev = 0.5;
  o.regularizer = 0.1;
  stages::RspTargets tg;
  tg.aspect.assign(s.topo.num_vertices(), 0.1);
  const stages::RspObjective obj(s.topo, s.geom, s.field, o, tg);
  const int n = 2 * s.topo.num_vertices() + s.topo.num_faces();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ud(-0.5, 0.5);
  VectorXd x(n), d(n);
  for (int k = 0; k < n; ++k) x[k] = ud(rng), d[k] = ud(rng);
  const double eps = 1e-6;
  VectorXd g, gp, gm;
  obj.gradient(x, g);
  const double fd = (obj.value(x + eps * d) - obj.value(x - eps * d)) / (2 * eps);
  EXPECT_NEAR(g.dot(d), fd, 1e-7 * std::abs(fd));
  obj.gradient(x + eps * d, gp);
  obj.gradient(x - eps * d, gm);
  std::vector<double> vals;
  obj.hessian_values(x, vals);
  ASSERT_EQ(vals.size(), obj.hessian_pattern().size());
  VectorXd hd = VectorXd::Zero(n);
  for (size_t k = 0; k < vals.size(); ++k) hd[obj.hessian_pattern()[k].first] += vals[k] * d[obj.hessian_pattern()[k].second];
  EXPECT_LT((hd - (gp - gm) / (2 * eps)).norm() / hd.norm(), 1e-6);
  EXPECT_TRUE(obj.depends_on_constant_u());
}

// ---------------------------------------------------------------------------------------------
// Exact-map consistency (RSP_MATH 9.1): exact (u, v, theta) of a smooth rectangular map.
struct ConsistencyRow {
  double h, mine, printed;
};

// Labelling offset of the field w.r.t. the intended angle: v flips sign for odd quarter turns.
int label_parity(const RspCase& s, int f) {
  return static_cast<int>(((std::lround((s.field.face_angle[f] - s.xi[f]) / (M_PI / 2)) % 4) + 4) % 4) % 2;
}

double mean_length(const RspCase& s) {
  double sum = 0;
  for (double l : s.geom.halfedge_length) sum += l;
  return sum / s.geom.halfedge_length.size();
}

ConsistencyRow planar_row(int n) {
  auto cm = test::planar_mesh(n);
  const auto cc = test::circumcenters(cm.mesh);
  // reference frame angle psi0 = 0.3 sin(2x) + 0.4 y (global), X1 = e_phi
  RspCase s = make_setup(std::move(cm), [cc](const RspCase& s, int f) {
    const Vec3& b1 = s.geom.face_basis_x[f];
    return 0.3 * std::sin(2 * cc[f].x()) + 0.4 * cc[f].y() - std::atan2(b1.y(), b1.x());
  });
  const int nv = s.topo.num_vertices(), nf = s.topo.num_faces();
  for (int e = 0; e < s.topo.num_edges(); ++e) EXPECT_EQ(s.field.edge_jump[e], 0);
  VectorXd x(2 * nv + nf);
  const int par = label_parity(s, 0);
  for (int v = 0; v < nv; ++v) {
    const double r = std::hypot(vertex(s, v).x(), vertex(s, v).y());
    x[v] = 0.5 * std::log(r);  // f = (atan2(y,x), -r^3/3): a = 1/r, b = r^2
    x[nv + v] = (par ? -1.0 : 1.0) * -1.5 * std::log(r);
  }
  for (int f = 0; f < nf; ++f) {
    EXPECT_EQ(label_parity(s, f), par);
    const double psi1 = std::atan2(cc[f].y(), cc[f].x()) + M_PI / 2;
    x[2 * nv + f] = psi1 - (0.3 * std::sin(2 * cc[f].x()) + 0.4 * cc[f].y());
  }
  const IntegrabilitySystem sys(s.topo, s.geom, s.field, stages::rsp_residual_edges(s.topo, {}, stages::RspBoundaryMode::aligned));
  VectorXd g;
  sys.residual(x, g);
  return {mean_length(s), max_abs(g), max_abs(printed_sign_residual(s, x))};
}

ConsistencyRow sphere_band_row(int n) {
  auto cm = test::sphere_band_mesh(n);
  const auto cc = test::circumcenters(cm.mesh);
  auto angles = [cc](const RspCase& s, int f, double& psi1, double& psi) {
    const Vec3 c = cc[f].normalized();
    const double lc = std::atan2(c.y(), c.x()), pc = std::asin(c.z());
    Vec3 e1(-std::sin(lc), std::cos(lc), 0.0);
    e1 -= e1.dot(s.geom.face_normal[f]) * s.geom.face_normal[f];
    psi1 = s.geom.angle_in_face(f, e1);
    psi = 0.3 * std::sin(2 * lc + pc);
  };
  RspCase s = make_setup(std::move(cm), [&](const RspCase& s, int f) {
    double psi1, psi;
    angles(s, f, psi1, psi);
    return psi1 - psi;
  });
  const int nv = s.topo.num_vertices(), nf = s.topo.num_faces();
  for (int e = 0; e < s.topo.num_edges(); ++e) EXPECT_EQ(s.field.edge_jump[e], 0);
  const int par = label_parity(s, 0);
  VectorXd x(2 * nv + nf);
  for (int v = 0; v < nv; ++v) {  // f = (lambda, phi + 0.3 sin 2phi): a = 1/cos phi, b = 1 + 0.6 cos 2phi
    const double ph = std::asin(std::clamp(vertex(s, v).z(), -1.0, 1.0));
    const double a = 1 / std::cos(ph), b = 1 + 0.6 * std::cos(2 * ph);
    x[v] = 0.5 * std::log(a * b);
    x[nv + v] = (par ? -1.0 : 1.0) * 0.5 * std::log(a / b);
  }
  for (int f = 0; f < nf; ++f) {
    double psi1, psi;
    angles(s, f, psi1, psi);
    x[2 * nv + f] = psi;
  }
  const IntegrabilitySystem sys(s.topo, s.geom, s.field, stages::rsp_residual_edges(s.topo, {}, stages::RspBoundaryMode::aligned));
  VectorXd g;
  sys.residual(x, g);
  return {mean_length(s), max_abs(g), max_abs(printed_sign_residual(s, x))};
}

ConsistencyRow cube_row(int n, double* sign_mismatch, int* odd_cones) {
  RspCase s = cube_setup(n);
  const int nv = s.topo.num_vertices(), nf = s.topo.num_faces();
  auto Gd = [](double q) { return 1 + 0.6 * q; };  // chart map G(s) = s + 0.3 s^2 per coordinate
  VectorXd x(2 * nv + nf);
  std::vector<double> vlab(3 * nf);
  const auto cc = test::circumcenters(s.cm.mesh);
  for (int f = 0; f < nf; ++f) {
    const int mlab = ((std::lround((s.field.face_angle[f] - s.xi[f]) / (M_PI / 2)) % 4) + 4) % 4;
    for (int c = 0; c < 3; ++c) {
      const int v = s.topo.from(3 * f + c);
      const auto st = test::cube_chart(s.cm.face_chart[f], vertex(s, v));
      x[v] = 0.5 * std::log(Gd(st[0]) * Gd(st[1]));
      vlab[3 * f + c] = (mlab % 2 ? -1.0 : 1.0) * 0.5 * std::log(Gd(st[0]) / Gd(st[1]));
    }
    x[2 * nv + f] = -cube_psi(cc[f]);
  }
  for (int v = 0; v < nv; ++v) {
    const int c0 = *s.topo.vertex_corners_begin(v);
    x[nv + v] = vlab[c0] * s.field.corner_sign[c0];
  }
  *sign_mismatch = 0;
  for (int c = 0; c < 3 * nf; ++c)
    *sign_mismatch = std::max(*sign_mismatch, std::abs(s.field.corner_sign[c] * x[nv + s.topo.from(c)] - vlab[c]));
  *odd_cones = 0;
  for (char o : s.field.vertex_odd_cone) *odd_cones += o;
  const IntegrabilitySystem sys(s.topo, s.geom, s.field, stages::rsp_residual_edges(s.topo, {}, stages::RspBoundaryMode::aligned));
  VectorXd g;
  sys.residual(x, g);
  return {mean_length(s), max_abs(g), max_abs(printed_sign_residual(s, x))};
}

// Order of convergence between the coarsest and the finest row.
double order(const std::vector<ConsistencyRow>& rows, double ConsistencyRow::*field) {
  return std::log(rows.front().*field / rows.back().*field) / std::log(rows.front().h / rows.back().h);
}

void expect_second_order(const std::string& name, const std::vector<ConsistencyRow>& rows) {
  for (const auto& r : rows)
    std::printf("  %-12s h=%.4f  max|G| corrected %.3e  printed %.3e\n", name.c_str(), r.h, r.mine, r.printed);
  const double p_mine = order(rows, &ConsistencyRow::mine), p_printed = order(rows, &ConsistencyRow::printed);
  std::printf("  %-12s order corrected %.2f, printed %.2f\n", name.c_str(), p_mine, p_printed);
  EXPECT_GT(p_mine, 1.5) << name;      // O(h^2): ~4x per halving (jitter costs a little)
  EXPECT_LT(p_printed, 1.2) << name;   // O(h): the printed Eq. 17 is not consistent
  for (size_t k = 1; k < rows.size(); ++k) EXPECT_LT(rows[k].mine, rows[k - 1].mine) << name;
  EXPECT_GT(rows.back().printed, 50 * rows.back().mine) << name;
}

TEST(RspConsistency, PlanarMapSecondOrder) { expect_second_order("planar", {planar_row(8), planar_row(16), planar_row(32)}); }

TEST(RspConsistency, SphereBandSecondOrder) {
  expect_second_order("sphere band", {sphere_band_row(8), sphere_band_row(16), sphere_band_row(32)});
}

TEST(RspConsistency, CubeCornerWithConeAndJumpsSecondOrder) {
  std::vector<ConsistencyRow> rows;
  for (int n : {8, 16, 32}) {
    double mismatch;
    int odd;
    rows.push_back(cube_row(n, &mismatch, &odd));
    EXPECT_LT(mismatch, 1e-12) << "sign bits reproduce the exact corner values of v";
    EXPECT_EQ(odd, 1) << "the corner vertex is the one odd cone";
  }
  expect_second_order("cube corner", rows);
}

// ---------------------------------------------------------------------------------------------
RspOptions quiet_options() {
  RspOptions o;
  o.verbose = false;
  return o;
}

// Reads the prototype's data file (tests/data/gen_rsp_prototype.py).
std::map<std::string, std::vector<double>> read_prototype(const std::string& path, int* iterations) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::map<std::string, std::vector<double>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "iterations") {
      ls >> *iterations;
    } else if (key == "xi" || key == "phi" || key == "u" || key == "v" || key == "theta") {
      int count;
      ls >> count;
      auto& vec = out[key];
      vec.resize(count);
      for (int k = 0; k < count; ++k) in >> vec[k];
      std::getline(in, line);
    }
  }
  return out;
}

TEST(RspSolver, AgreesWithPrototypeOnSpherifiedCube) {
  const RspCase s = sphere_cube_setup(8);
  int proto_its = -1;
  auto proto = read_prototype(std::string(RSP_SOURCE_DIR) + "/tests/data/rsp_prototype_spherified_cube_n8.txt", &proto_its);
  const int nv = s.topo.num_vertices(), nf = s.topo.num_faces();
  ASSERT_EQ(static_cast<int>(proto["u"].size()), nv);
  ASSERT_EQ(static_cast<int>(proto["theta"].size()), nf);
  // same mesh and cross field (vertex order and geometry of meshes.py)
  double xi_err = 0;
  for (int f = 0; f < nf; ++f) xi_err = std::max(xi_err, std::abs(core::wrap_angle(s.xi[f] - proto["xi"][f])));
  EXPECT_LT(xi_err, 1e-12);
  // the labelling may differ by a global quarter-turn at the seed: v flips sign for odd turns
  const long turns = std::lround((s.field.face_angle[0] - proto["phi"][0]) / (M_PI / 2));
  const double vs = turns % 2 ? -1.0 : 1.0;
  for (int f = 0; f < nf; ++f)
    EXPECT_NEAR(std::cos(2 * (s.field.face_angle[f] - proto["phi"][f])), turns % 2 ? -1.0 : 1.0, 1e-12);

  RspOptions o = quiet_options();  // defaults: isometric (w = 0.5), eps = 1e-2, proximal 1e-8
  o.pin_odd_cones = false;         // the prototype's formulation: v free at the 8 odd cones
  const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o);
  ASSERT_TRUE(sol.converged);
  double du = 0, dv = 0, dt = 0;
  for (int v = 0; v < nv; ++v) du = std::max(du, std::abs(sol.u[v] - proto["u"][v]));
  for (int v = 0; v < nv; ++v) dv = std::max(dv, std::abs(sol.v[v] - vs * proto["v"][v]));
  for (int f = 0; f < nf; ++f) dt = std::max(dt, std::abs(sol.theta[f] - proto["theta"][f]));
  std::printf("  [%s %.3fs] prototype %d its, C++ %d its, max|G| %.2e; max diff u %.2e v %.2e theta %.2e\n", sol.linear_solver.c_str(), sol.seconds, proto_its,
              sol.iterations, sol.max_residual, du, dv, dt);
  EXPECT_LT(du, 1e-8);
  EXPECT_LT(dv, 1e-8);
  EXPECT_LT(dt, 1e-8);
  EXPECT_LE(std::abs(sol.iterations - proto_its), 1);
  EXPECT_LT(sol.max_residual, 1e-9);
  EXPECT_FALSE(sol.gauge_u);
  // the log is per iteration, residuals end below tolerance, steps in (0, 1]
  ASSERT_EQ(static_cast<int>(sol.log.size()), sol.iterations);
  EXPECT_EQ(sol.log.back().step, 1.0);
  for (const auto& it : sol.log) EXPECT_GT(it.step, 0.0);
  EXPECT_LT(sol.log.back().max_residual, 1e-9);
}

TEST(RspSolver, ConformalLimit) {
  const RspCase s = sphere_cube_setup(6);
  const int nv = s.topo.num_vertices();
  auto conformal_residual = [&](const RspSolution& sol) {
    double r = 0;
    for (int e = 0; e < s.topo.num_edges(); ++e) {
      const int h0 = s.topo.edge_h0(e), h1 = s.topo.edge_h1(e);
      const int i = s.topo.from(h0), j = s.topo.to(h0);
      r = std::max(r, std::abs(s.geom.edge_cot_weight[e] * (sol.u[j] - sol.u[i]) + sol.theta[h0 / 3] -
                               sol.theta[h1 / 3] - s.field.edge_omega0[e]));
    }
    return r;
  };
  auto max_v = [&](const RspSolution& sol) {
    double m = 0;
    for (int v = 0; v < nv; ++v) m = std::max(m, std::abs(sol.v[v]));
    return m;
  };
  // (a) conformal distortion (w = 1): v = 0 is feasible, so v vanishes and G reduces to the cotan
  //     conformal condition; u is only fixed up to a constant (gauge).
  RspOptions o = quiet_options();
  o.distortion_weight = 1.0;
  const RspSolution conf = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o);
  EXPECT_TRUE(conf.gauge_u);
  // v is pinned by grad Phi = 4 A_i v_i, so ||grad L|| < 1e-9 resolves it to ~1e-9 / (4 min A_i)
  EXPECT_LT(max_v(conf), 1e-8);
  EXPECT_LT(conformal_residual(conf), 1e-8);
  double mean_u = 0;
  for (int v = 0; v < nv; ++v) mean_u += s.geom.vertex_area[v] * conf.u[v];
  EXPECT_NEAR(mean_u, 0.0, 1e-12);
  // (b) isometric distortion with a growing regularizer: v -> 0, conformal residual follows v.
  double prev_v = 1e9;
  for (double eps : {1e-2, 1e1, 1e4}) {
    o.distortion_weight = 0.5;
    o.regularizer = eps;
    const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o);
    std::printf("  eps %.0e: its %d, max|v| %.3e, conformal residual %.3e\n", eps, sol.iterations, max_v(sol),
                conformal_residual(sol));
    EXPECT_LT(max_v(sol), 0.5 * prev_v);
    prev_v = max_v(sol);
  }
  EXPECT_LT(prev_v, 1e-3);
}


TEST(RspSolver, InitializationIndependence) {
  // Paper 6.2 / Fig. 21: (2) theta = 0 with u, v uniform in [-1, 1]; (3) u = v = 0 with theta uniform
  // in [-pi, pi); (4) everything random (moderate range: with u, v in [-1, 1] AND random theta the
  // authors' step rule can stall near a saddle, in the numpy prototype as well; paper 6.2).
  const RspCase s = sphere_cube_setup(6);
  const int nv = s.topo.num_vertices(), nf = s.topo.num_faces();
  const RspOptions o = quiet_options();
  const RspSolution ref = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o);
  struct Init {
    double uv, th;
    unsigned seed;
  };
  for (const Init& init : {Init{1.0, 0.0, 1}, Init{1.0, 0.0, 2}, Init{0.0, M_PI, 1}, Init{0.0, M_PI, 2},
                           Init{0.3, M_PI / 4, 1}, Init{0.3, M_PI / 4, 2}}) {
    std::mt19937 rng(init.seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<double> x0(2 * nv + nf);
    for (int k = 0; k < 2 * nv; ++k) x0[k] = init.uv * unit(rng);
    for (int f = 0; f < nf; ++f) x0[2 * nv + f] = init.th * unit(rng);
    const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o, {}, x0);
    const double d = testing::solution_distance(sol, ref);
    std::printf("  u,v in +-%.2f, theta in +-%.2f, seed %u: %d its (zero start %d), max diff %.2e\n", init.uv, init.th,
                init.seed, sol.iterations, ref.iterations, d);
    EXPECT_LT(d, 1e-6);
  }
}

TEST(RspSolver, CubeCornerOneSidedAndFreeBoundary) {
  const RspCase s = cube_setup(8);
  for (auto mode : {stages::RspBoundaryMode::aligned, stages::RspBoundaryMode::one_sided}) {
    RspOptions o = quiet_options();
    o.boundary_mode = mode;
    const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o);
    EXPECT_TRUE(sol.converged);
    EXPECT_LT(sol.max_residual, 1e-9);
    EXPECT_LE(sol.iterations, 4);  // prototype: 2 (nearly isometric problem)
    EXPECT_EQ(sol.num_fixed_faces, 0);
  }
}

// Planar annulus with the polar frame (X1 = e_phi, tangent to both boundary circles).
RspCase annulus_setup() {
  auto cm = test::planar_annulus(48, 8);
  const auto cc = test::circumcenters(cm.mesh);
  return make_setup(
      std::move(cm),
      [cc](const RspCase& s, int f) { return s.geom.angle_in_face(f, Vec3(-cc[f].y(), cc[f].x(), 0.0)); }, true);
}

TEST(RspSolver, AlignedBoundaryFixesThetaOnAnnulus) {
  const RspCase s = annulus_setup();
  const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, quiet_options());
  ASSERT_TRUE(sol.converged);
  const auto fixed = stages::rsp_fixed_faces(s.topo, s.constrained, stages::RspBoundaryMode::aligned);
  int nfixed = 0;
  for (int f = 0; f < s.topo.num_faces(); ++f)
    if (fixed[f]) {
      ++nfixed;
      EXPECT_EQ(sol.theta[f], 0.0);
    }
  EXPECT_EQ(nfixed, 2 * 48);
  EXPECT_EQ(sol.num_fixed_faces, nfixed);
  EXPECT_LT(sol.max_residual, 1e-9);
}

TEST(RspSolver, PrescribedBoundaryValuesHoldExactlyOnAnnulus) {
  const RspCase s = annulus_setup();
  const int nv = s.topo.num_vertices();
  using Q = stages::RspPrescribedQuantity;
  for (Q q : {Q::u, Q::v, Q::u_minus_v, Q::u_plus_v}) {
    RspOptions o = quiet_options();
    o.boundary_mode = stages::RspBoundaryMode::prescribed;
    o.prescribed_quantity = q;
    stages::RspTargets tg;  // inner circle p = 0.2 + 0.1 cos(angle), outer circle free (paper Fig. 18)
    tg.boundary_values.assign(nv, std::nan(""));
    int count = 0;
    for (int v = 0; v < nv; ++v)
      if (s.topo.is_boundary_vertex(v) && s.cm.chart_uv[v][1] < 0.75)
        tg.boundary_values[v] = 0.2 + 0.1 * std::cos(s.cm.chart_uv[v][0]), ++count;
    ASSERT_EQ(count, 48);
    const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o, tg);
    ASSERT_TRUE(sol.converged);
    double err = 0;
    for (int v = 0; v < nv; ++v) {
      if (std::isnan(tg.boundary_values[v])) continue;
      const double val = q == Q::u ? sol.u[v] : q == Q::v ? sol.v[v] : q == Q::u_minus_v ? sol.u[v] - sol.v[v] : sol.u[v] + sol.v[v];
      err = std::max(err, std::abs(val - tg.boundary_values[v]));
    }
    std::printf("  prescribed %d: %d its, max|G| %.2e, max boundary error %.2e\n", static_cast<int>(q), sol.iterations,
                sol.max_residual, err);
    EXPECT_LT(err, 1e-12);
    EXPECT_LT(sol.max_residual, 1e-9);
    EXPECT_FALSE(sol.gauge_u && q != Q::v);
  }
}

TEST(RspSolver, FailuresAreStageErrorsWithResiduals) {
  const RspCase s = sphere_cube_setup(4);
  RspOptions o = quiet_options();
  o.max_iterations = 1;
  try {
    stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o);
    FAIL() << "expected no convergence";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("no convergence after 1 Newton iterations"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max|G| = "), std::string::npos) << e.what();
  }
  o = quiet_options();
  o.distortion_weight = 1.5;
  try {
    stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o);
    FAIL() << "expected bad_config";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
    EXPECT_NE(std::string(e.what()).find("distortion_weight"), std::string::npos);
  }
  // curvature objective without its target
  o = quiet_options();
  o.curvature = 1.0;
  EXPECT_THROW(stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, o), core::Error);
}

TEST(RspSolver, OtherObjectivesConverge) {
  const RspCase s = sphere_cube_setup(6);
  const int nv = s.topo.num_vertices();
  struct Case {
    const char* name;
    RspOptions o;
  };
  std::vector<Case> cases;
  {
    RspOptions o = quiet_options();
    o.alignment = 1.0;
    cases.push_back({"alignment", o});
  }
  {
    RspOptions o = quiet_options();
    o.distortion_weight = 0.0;
    o.curvature = 1.0;
    cases.push_back({"curvature", o});
  }
  stages::RspTargets tg;
  tg.aspect.assign(nv, 0.0);
  for (const auto& c : cases) {
    const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, s.constrained, c.o, tg);
    std::printf("  %s: %d its, max|G| %.2e, Phi %.6g\n", c.name, sol.iterations, sol.max_residual, sol.objective);
    EXPECT_TRUE(sol.converged) << c.name;
    EXPECT_LT(sol.max_residual, 1e-9) << c.name;
    EXPECT_LT(sol.iterations, 30) << c.name;
  }
  // Chebyshev (paper 6.6) on the developable cube corner: the zero start is already a net with
  // d^2 = 2 (log 2 shift of the code's form), so a pure Chebyshev target moves u by -log(2)/2.
  const RspCase c = cube_setup(8);
  RspOptions o = quiet_options();
  o.distortion = 0.0;
  o.chebyshev = 1.0;
  o.regularizer = 1e-4;
  const RspSolution sol = stages::solve_rsp(c.topo, c.geom, c.field, c.constrained, o);
  std::printf("  chebyshev: %d its, max|G| %.2e, Phi %.3e\n", sol.iterations, sol.max_residual, sol.objective);
  EXPECT_LT(sol.max_residual, 1e-9);
  EXPECT_LT(sol.objective, 1e-6);
}

}  // namespace
}  // namespace rsp
