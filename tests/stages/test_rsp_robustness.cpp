// Robustness of the rsp solve with the default pipeline features -> frame_field -> rsp (issues 3, 8):
// a deliberately bad triangulation (long thin obtuse triangles, negative cotan weights) of a smooth
// torus, vertex- and face-order independence on a MAMBO model with sharp features, and the
// initialization independence of paper 6.2 on that model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <array>
#include <tuple>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/load/load_stage.h"
#include "stages/rsp/rsp_solver.h"
#include "tests/stages/rsp_solution_distance.h"

namespace rsp {
namespace {

using stages::FrameField;
using stages::RspOptions;
using stages::RspSolution;

struct PipelineRun {
  stages::FeatureMesh fm;
  FrameField field;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  RspSolution sol;
};

PipelineRun run_default(const core::Mesh& mesh) {
  PipelineRun r;
  r.fm = stages::detect_features(mesh);
  r.field = stages::compute_frame_field(r.fm);
  r.topo = core::HalfedgeMesh(r.fm.mesh.triangles, r.fm.mesh.num_vertices());
  r.geom = core::compute_geometry(r.fm.mesh, r.topo);
  r.sol = stages::solve_rsp(r.topo, r.geom, r.field, r.fm.edge_constrained, RspOptions{});
  return r;
}

// Torus (R = 1, r = 0.4) on an offset grid: row j of the minor direction is shifted by half a cell
// in the major direction, and the rows are 4x closer than the columns, so every triangle is an
// isosceles sliver with a 128 degree apex: each major-direction edge faces two obtuse angles.
core::Mesh sliver_torus(int nu, int nv) {
  core::Mesh m;
  m.vertices.resize(nu * nv, 3);
  auto id = [&](int i, int j) { return ((j % nv + nv) % nv) * nu + ((i % nu) + nu) % nu; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double a = 2 * M_PI * (i + 0.5 * (j % 2)) / nu, b = 2 * M_PI * j / nv;
      m.vertices.row(id(i, j)) << (1 + 0.4 * std::cos(b)) * std::cos(a), (1 + 0.4 * std::cos(b)) * std::sin(a),
          0.4 * std::sin(b);
    }
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      if (j % 2 == 0) {  // row j unshifted, row j+1 shifted by +1/2
        tris.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        tris.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {           // row j shifted, row j+1 unshifted
        tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      }
    }
  m.triangles.resize(static_cast<int>(tris.size()), 3);
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) m.triangles(f, c) = tris[f][c];
  return m;
}

TEST(RspRobustness, SliverTriangulationWithNegativeCotansConverges) {
  // Issue 8: negative cotan weights (non-Delaunay input) are normal. nu = 12 columns (cell 0.52),
  // nv = 20 rows (cell 0.126): apex angle 2 atan(0.26 / 0.126) = 128 degrees.
  const core::Mesh mesh = sliver_torus(12, 20);
  const PipelineRun r = run_default(mesh);
  int negative = 0, obtuse = 0;
  for (int e = 0; e < r.topo.num_edges(); ++e) negative += r.geom.edge_cot_weight[e] < 0;
  for (double a : r.geom.corner_angle) obtuse += a > M_PI / 2;
  std::printf("  sliver torus: %d faces, %d obtuse corners, %d of %d edges with negative cotan weight, %d cones, "
              "%d its, max|G| %.2e\n", r.topo.num_faces(), obtuse, negative, r.topo.num_edges(),
              static_cast<int>(r.field.cones.size()), r.sol.iterations, r.sol.max_residual);
  EXPECT_EQ(obtuse, r.topo.num_faces());           // one obtuse corner per triangle
  EXPECT_GE(negative, r.topo.num_edges() / 3 - 1);  // every major-direction edge
  EXPECT_EQ(r.topo.num_faces(), 2 * 12 * 20);       // no sharp edges, no refinement
  EXPECT_TRUE(r.sol.converged);
  EXPECT_LT(r.sol.max_residual, 1e-9);
  EXPECT_LE(r.sol.iterations, 20);
}

core::Mesh mesh_from(const std::vector<std::array<double, 3>>& v, const std::vector<std::array<int, 3>>& t) {
  core::Mesh m;
  m.vertices.resize(static_cast<int>(v.size()), 3);
  for (int i = 0; i < static_cast<int>(v.size()); ++i) m.vertices.row(i) << v[i][0], v[i][1], v[i][2];
  m.triangles.resize(static_cast<int>(t.size()), 3);
  for (int f = 0; f < static_cast<int>(t.size()); ++f) m.triangles.row(f) << t[f][0], t[f][1], t[f][2];
  core::normalize_area(m);
  return m;
}

double max_abs_value(const RspSolution& s) {
  double m = 0;
  for (double x : s.u) m = std::max(m, std::abs(x));
  for (double x : s.v) m = std::max(m, std::abs(x));
  for (double x : s.theta) m = std::max(m, std::abs(x));
  return m;
}

TEST(RspRobustness, AllFeatureOctahedronSolves) {
  // Issue 8: every edge of an octahedron is sharp (dihedral 109.5 deg), so every face is refined at its
  // barycentre (8 -> 24 faces) and every face is feature-aligned (theta fixed). The 8 barycentres are
  // odd cones (index +1/4) whose whole ring is fixed: pinning v there gave 24 integrability rows on 20
  // free unknowns ("over-constrained: 24 integrability rows + 32 linear rows > 52 unknowns"); they stay
  // free now and the (linear in u, v) rows are solved exactly.
  const core::Mesh mesh = mesh_from({{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}},
                                    {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}});
  const PipelineRun r = run_default(mesh);
  EXPECT_EQ(r.topo.num_faces(), 24);
  EXPECT_EQ(r.sol.num_fixed_faces, 24);
  EXPECT_EQ(r.sol.num_residual_rows, 24);      // the 24 spokes from barycentres to corners
  EXPECT_EQ(r.sol.num_pinned_odd_cones, 0);
  EXPECT_EQ(r.sol.num_free_odd_cones, 8);
  ASSERT_TRUE(r.sol.converged) << r.sol.failure;
  EXPECT_LT(r.sol.max_residual, 1e-9);
  EXPECT_LE(r.sol.iterations, 5);              // measured 3
  EXPECT_EQ(r.sol.merit_steps, 0);
  for (double t : r.sol.theta) EXPECT_EQ(t, 0.0);  // all faces aligned
  // u is equal at the 8 barycentres (the free odd cones). The 6 corners are not all equal: the
  // barycentres' corner-sign cuts start at a corner chosen by geometry (frame_field
  // canonical_odd_cone_cuts, for vertex-order independence), and among three equal corners the tie
  // is broken by direction, which the octahedron's symmetry does not respect (measured: -0.1105,
  // -0.0833 at +x, -x, -0.1004 at the other four). The old symmetric answer came from a pinwheel
  // in the face numbering. Order independence is tested in test_frame_field_order.cpp.
  for (int i = 7; i < 14; ++i) EXPECT_NEAR(r.sol.u[i], r.sol.u[6], 1e-9);
  for (int i = 1; i < 6; ++i) EXPECT_NEAR(r.sol.u[i], r.sol.u[0], 0.05);
  EXPECT_GT(std::abs(r.sol.u[6] - r.sol.u[0]), 1e-3);  // not the trivial solution: the cones scale
}

TEST(RspRobustness, AllFeatureCubeGivesTheTrivialSolution) {
  // Issue 8: a cube whose 12 edges are features. The feature-aligned reference frame is already
  // integrable (each face is a flat square aligned with its edges), so x = 0 is the solution: 0
  // Newton iterations, u = v = theta = 0.
  const core::Mesh mesh = mesh_from({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
                                    {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                     {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}});
  const PipelineRun r = run_default(mesh);
  EXPECT_EQ(r.topo.num_faces(), 48);  // 12 barycentre splits + 6 diagonal midpoint splits
  EXPECT_EQ(static_cast<int>(r.field.cones.size()), 8);  // +1/4 at the corners
  ASSERT_TRUE(r.sol.converged) << r.sol.failure;
  EXPECT_EQ(r.sol.iterations, 0);
  EXPECT_LT(r.sol.max_residual, 1e-12);
  EXPECT_LT(max_abs_value(r.sol), 1e-12);
}

std::string mambo_path(const std::string& name) { return std::string(RSP_SHARED_DATA_DIR) + "/mambo/" + name; }

// The model's default run, computed once for the tests below.
const PipelineRun& mambo_reference() {
  static const PipelineRun run = [] {
    const stages::LoadResult loaded = stages::load_mesh(mambo_path("M2.obj"));
    return run_default(loaded.mesh);
  }();
  return run;
}

bool lex_less(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b) {
  return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]);
}

TEST(RspRobustness, MamboM9ConvergesWithInertiaCorrection) {
  // Issue 8: on M9 the plain Newton-KKT steps fail the inertia test from iteration 5 on (H indefinite
  // on ker J: the steps head for a saddle); at max|G| ~ 1e-2 the KKT matrix turns singular (steps grow
  // 30x per iteration at a fixed point) and the authors' rule and the merit fallback collapse (default
  // options: 200 its, max|G| 1.9e-3 in the census). With RspOptions::inertia_correction those steps
  // are replaced by proximal-corrected merit steps: measured 29 its, 14 of them corrected.
  const std::string path = mambo_path("M9.obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const stages::LoadResult loaded = stages::load_mesh(path);
  const stages::FeatureMesh fm = stages::detect_features(loaded.mesh);
  const FrameField field = stages::compute_frame_field(fm);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  RspOptions o;
  o.inertia_correction = true;
  o.throw_on_failure = false;
  const RspSolution sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, o);
  ASSERT_TRUE(sol.converged) << sol.failure;
  EXPECT_LT(sol.max_residual, 1e-9);
  EXPECT_GT(sol.inertia_corrections, 0);
  EXPECT_LE(sol.iterations, 40);
}

TEST(RspRobustness, MamboVertexAndFaceOrderIndependenceWithFeatures) {
  // Issue 8: a shuffled copy (vertices and faces; corner order kept) gives the same features, cones,
  // iteration count and solution after renumbering. Refined vertices are matched by position.
  if (!std::filesystem::exists(mambo_path("M2.obj"))) GTEST_SKIP() << "missing " << mambo_path("M2.obj");
  const stages::LoadResult loaded = stages::load_mesh(mambo_path("M2.obj"));
  const core::Mesh& in = loaded.mesh;
  const int nv = in.num_vertices(), nf = in.num_faces();
  std::vector<int> pv(nv), pf(nf);
  std::iota(pv.begin(), pv.end(), 0);
  std::iota(pf.begin(), pf.end(), 0);
  std::mt19937 rng(11);
  std::shuffle(pv.begin(), pv.end(), rng);
  std::shuffle(pf.begin(), pf.end(), rng);
  core::Mesh sh;
  sh.vertices.resize(nv, 3);
  sh.triangles.resize(nf, 3);
  for (int v = 0; v < nv; ++v) sh.vertices.row(pv[v]) = in.vertices.row(v);
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) sh.triangles(pf[f], c) = pv[in.triangles(f, c)];
  const PipelineRun& a = mambo_reference();
  const PipelineRun b = run_default(sh);
  ASSERT_TRUE(a.sol.converged && b.sol.converged);
  ASSERT_EQ(a.fm.mesh.num_vertices(), b.fm.mesh.num_vertices());
  ASSERT_EQ(a.fm.mesh.num_faces(), b.fm.mesh.num_faces());
  EXPECT_GT(a.sol.num_fixed_faces, 100);
  EXPECT_EQ(a.sol.num_fixed_faces, b.sol.num_fixed_faces);
  EXPECT_EQ(a.field.cones.size(), b.field.cones.size());
  EXPECT_EQ(a.sol.iterations, b.sol.iterations);
  // Vertex map by position.
  const int mv = a.fm.mesh.num_vertices();
  std::vector<int> oa(mv), ob(mv), map(mv);
  std::iota(oa.begin(), oa.end(), 0);
  std::iota(ob.begin(), ob.end(), 0);
  std::sort(oa.begin(), oa.end(), [&](int x, int y) { return lex_less(a.fm.mesh.vertices.row(x), a.fm.mesh.vertices.row(y)); });
  std::sort(ob.begin(), ob.end(), [&](int x, int y) { return lex_less(b.fm.mesh.vertices.row(x), b.fm.mesh.vertices.row(y)); });
  for (int k = 0; k < mv; ++k) {
    ASSERT_EQ((a.fm.mesh.vertices.row(oa[k]) - b.fm.mesh.vertices.row(ob[k])).norm(), 0.0);
    map[oa[k]] = ob[k];
  }
  // Face map by the (rotated to the smallest) mapped vertex triple.
  std::map<std::array<int, 3>, std::pair<int, int>> face_b;  // triple -> (face, corner offset)
  for (int f = 0; f < b.topo.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      face_b[{b.fm.mesh.triangles(f, c), b.fm.mesh.triangles(f, (c + 1) % 3), b.fm.mesh.triangles(f, (c + 2) % 3)}] = {f, c};
  double du = 0, dtheta = 0, dv = 0;
  int cones_a = 0, cones_b = 0;
  for (int v = 0; v < mv; ++v) {
    du = std::max(du, std::abs(a.sol.u[v] - b.sol.u[map[v]]));
    cones_a += a.field.vertex_index[v] != 0;
    cones_b += b.field.vertex_index[map[v]] == a.field.vertex_index[v] && a.field.vertex_index[v] != 0;
  }
  EXPECT_EQ(cones_a, cones_b);  // same cone positions and indices
  for (int f = 0; f < a.topo.num_faces(); ++f) {
    const std::array<int, 3> t{map[a.fm.mesh.triangles(f, 0)], map[a.fm.mesh.triangles(f, 1)], map[a.fm.mesh.triangles(f, 2)]};
    const auto it = face_b.find(t);
    ASSERT_NE(it, face_b.end()) << "face " << f << " has no counterpart";
    const int g = it->second.first;
    ASSERT_EQ(it->second.second, 0) << "corner order changed";
    // Absolute frame angle phi + theta agrees modulo quarter turns; k odd swaps X1 and X2 (v -> -v).
    const double diff = (a.field.face_angle[f] + a.sol.theta[f]) - (b.field.face_angle[g] + b.sol.theta[g]);
    const long k = std::lround(diff / (M_PI / 2));
    dtheta = std::max(dtheta, std::abs(diff - k * M_PI / 2));
    const double flip = (k % 2 != 0) ? -1.0 : 1.0;
    for (int c = 0; c < 3; ++c) {
      const int va = a.fm.mesh.triangles(f, c);
      const double ca = a.field.corner_sign[3 * f + c] * a.sol.v[va];
      const double cb = b.field.corner_sign[3 * g + c] * b.sol.v[map[va]];
      dv = std::max(dv, std::abs(ca - flip * cb));
    }
  }
  std::printf("  M2 shuffled: %d / %d its, %d cones, max diff u %.2e, corner v %.2e, frame angle %.2e\n",
              a.sol.iterations, b.sol.iterations, cones_a, du, dv, dtheta);
  EXPECT_LT(du, 1e-8);
  EXPECT_LT(dv, 1e-8);
  EXPECT_LT(dtheta, 1e-8);
}

// u, v uniform from `unit` (drawn in this order from rng), theta 0: the start of the M2 tests below.
std::vector<double> random_uv_start(int nv, int nf, std::mt19937& rng, std::uniform_real_distribution<double>& unit) {
  std::vector<double> x0(2 * nv + nf, 0.0);
  for (int k = 0; k < 2 * nv; ++k) x0[k] = unit(rng);
  return x0;
}

// Largest difference of u, v and of theta modulo 2 pi between two solutions of one mesh.
double max_difference_mod_2pi(const RspSolution& s, const RspSolution& ref) {
  double d = 0;
  for (size_t i = 0; i < ref.u.size(); ++i) d = std::max({d, std::abs(s.u[i] - ref.u[i]), std::abs(s.v[i] - ref.v[i])});
  for (size_t f = 0; f < ref.theta.size(); ++f) d = std::max(d, std::abs(core::wrap_angle(s.theta[f] - ref.theta[f])));
  return d;
}

// Paper 6.2 / Fig. 21 with random u, v in [-1, 1] and theta = 0 (the start of rsp_census --random-start):
// the solve reaches the zero start's solution. Measured (session 8): seeds 3 / 4 / 7 converge in 24 its
// with the authors' step rule, max difference 1.4e-13 / 2.3e-11 / 1.5e-13 (zero start: 10 its).
TEST(RspRobustness, MamboInitializationIndependenceRandomUV) {
  if (!std::filesystem::exists(mambo_path("M2.obj"))) GTEST_SKIP() << "missing " << mambo_path("M2.obj");
  const PipelineRun& a = mambo_reference();
  ASSERT_TRUE(a.sol.converged);
  const int nv = a.topo.num_vertices(), nf = a.topo.num_faces();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const std::vector<double> x0 = random_uv_start(nv, nf, rng, unit);
  RspOptions o;
  o.throw_on_failure = false;
  const RspSolution s = stages::solve_rsp(a.topo, a.geom, a.field, a.fm.edge_constrained, o, {}, x0);
  const double d = max_difference_mod_2pi(s, a.sol);
  std::printf("  M2 random u, v (theta 0): converged %d, %d its (%d merit steps, %d attempts), Phi %.10g vs zero start "
              "%.10g (%d its), max diff %.2e\n", s.converged, s.iterations, s.merit_steps, s.attempts, s.objective,
              a.sol.objective, a.sol.iterations, d);
  ASSERT_TRUE(s.converged) << s.failure;
  EXPECT_EQ(s.attempts, 1);
  EXPECT_LT(s.max_residual, 1e-9);
  EXPECT_LE(s.iterations, 40);  // measured 24
  EXPECT_GT(std::abs(x0[0] - s.u[0]), 0.0);  // the start was not the solution
  EXPECT_NEAR(s.objective, a.sol.objective, 1e-9 * std::max(1.0, a.sol.objective));
  EXPECT_LT(d, 1e-6);
}


// u, v uniform in [-1, 1], then theta uniform in [-a, a] on the free faces (fixed faces keep their
// target 0), drawn in this order from std::mt19937(seed).
std::vector<double> random_start(const PipelineRun& r, double a, unsigned seed) {
  const int nv = r.topo.num_vertices(), nf = r.topo.num_faces();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> x0 = random_uv_start(nv, nf, rng, unit);
  for (int f = 0; f < nf; ++f) x0[2 * nv + f] = r.field.face_fixed[f] ? 0.0 : a * unit(rng);
  return x0;
}

// Paper 6.2 / Fig. 21 on a model with sharp features, u, v uniform in [-1, 1] and theta uniform in
// [-1, 1] (radians) on the free faces, default options: the zero start's solution for seeds 1-3
// (measured session 10: 30 / 29 / 29 its, authors' step rule only, max difference 1e-12 .. 4e-12;
// zero start 10 its). Wider theta ranges FAIL with the default options (measured, seeds 1-3):
// a = pi/2: 99-103 its over 2 attempts, max|G| 2e-3 .. 9e-3, Phi 1.2 .. 5.3 vs 0.5308; a = pi:
// 50-78 its, Phi 436 .. 865. The random theta puts jumps of up to 2a into the linear
// theta_f0 - theta_f1 terms of G (a = pi: max|G| 7.5, ||r|| 283 at the start), the authors' rule takes
// t = beta / ||r|| ~ 0.004 steps, the stall test hands over to the merit fallback, whose full steps blow
// max|G| up and whose inertia-tested steps end at a saddle-like point (paper 6.2: "using large random
// initial values it can get stuck near a saddle point"). A theta-only least-squares fit of G at
// u = v = 0 before the solve makes a = pi converge here (24 its) but replaces the caller's theta, so it
// was not kept (session 10 note). On spot no random start tried reaches the zero start's solution: a
// lower minimum exists there (Phi 0.029622 vs 0.034000), see the session 10 note.
TEST(RspRobustness, MamboInitializationIndependence) {
  if (!std::filesystem::exists(mambo_path("M2.obj"))) GTEST_SKIP() << "missing " << mambo_path("M2.obj");
  const PipelineRun& a = mambo_reference();
  ASSERT_TRUE(a.sol.converged);
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<double> x0 = random_start(a, 1.0, seed);
    RspOptions o;
    o.throw_on_failure = false;
    const RspSolution s = stages::solve_rsp(a.topo, a.geom, a.field, a.fm.edge_constrained, o, {}, x0);
    const double d = max_difference_mod_2pi(s, a.sol);
    std::printf("  M2 random u, v, theta in [-1, 1], seed %u: converged %d, %d its (%d merit steps, %d attempts), "
                "Phi %.10g vs zero start %.10g (%d its), max diff %.2e\n", seed, s.converged, s.iterations,
                s.merit_steps, s.attempts, s.objective, a.sol.objective, a.sol.iterations, d);
    ASSERT_TRUE(s.converged) << s.failure;
    EXPECT_EQ(s.attempts, 1);
    EXPECT_LT(s.max_residual, 1e-9);
    EXPECT_LE(s.iterations, 40);  // measured 29-30
    EXPECT_NEAR(s.objective, a.sol.objective, 1e-9 * std::max(1.0, a.sol.objective));
    EXPECT_LT(d, 1e-6);
    EXPECT_LT(testing::solution_distance(s, a.sol), 1e-6);
  }
}

}  // namespace
}  // namespace rsp
