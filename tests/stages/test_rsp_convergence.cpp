// Convergence properties of the rsp solve (issue 8): initialization independence on spot, vertex-
// and face-order independence, and the merit line search fallback (RSP_MATH 5.4 "Alternative").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/load/load_stage.h"
#include "stages/rsp/rsp_solver.h"
#include "tests/support/rsp_test_meshes.h"

namespace rsp {
namespace {

using stages::FrameField;
using stages::RspOptions;
using stages::RspSolution;

// Max difference of two solutions of the same problem (same reference frame).
double max_difference(const RspSolution& a, const RspSolution& b) {
  double d = 0;
  for (size_t i = 0; i < a.u.size(); ++i) d = std::max({d, std::abs(a.u[i] - b.u[i]), std::abs(a.v[i] - b.v[i])});
  for (size_t f = 0; f < a.theta.size(); ++f) d = std::max(d, std::abs(a.theta[f] - b.theta[f]));
  return d;
}

TEST(RspConvergence, SpotRandomScaleStartConvergesThroughTheMeritFallback) {
  // Paper 6.2 / Fig. 21 start: u, v uniform in [-1, 1], theta = 0, default options. spot's sharp edges
  // are all dropped by the noise filter, so this is also the gauge-singular case (closed, no fixed face).
  // Measured: before v was pinned at the 52 odd cones this start did not converge in 200 iterations
  // (max|G| 3.4e-2); now it converges, with merit fallback steps. It reaches ANOTHER local minimum than
  // the zero start (lower Phi, theta rotated by ~pi/4 on average), so the paper's "same solution"
  // does not hold on spot; the test checks convergence and KKT accuracy, and that it is a distinct,
  // better minimum (a regression guard on that finding).
  std::string path = std::string(RSP_SHARED_DATA_DIR) + "/spot.obj";
  if (!std::filesystem::exists(path)) path = std::string(RSP_SOURCE_DIR) + "/examples/spot.obj";  // bundled copy
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const stages::LoadResult loaded = stages::load_mesh(path);
  const stages::FeatureMesh fm = stages::detect_features(loaded.mesh);
  const FrameField field = stages::compute_frame_field(fm);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  const int nv = topo.num_vertices(), nf = topo.num_faces();
  const RspOptions o;
  const RspSolution ref = stages::solve_rsp(topo, geom, field, fm.edge_constrained, o);
  ASSERT_TRUE(ref.converged);
  EXPECT_EQ(ref.num_fixed_faces, 0);
  EXPECT_LT(ref.max_residual, 1e-9);
  EXPECT_LE(ref.iterations, 12);  // issue 8: gauge-singular case in <= 12 Newton iterations
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> x0(2 * nv + nf, 0.0);
  for (int k = 0; k < 2 * nv; ++k) x0[k] = unit(rng);
  const RspSolution sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, o, {}, x0);
  const double d = max_difference(sol, ref);
  std::printf("  spot: zero start %d its (%d merit steps), random u,v start %d its (%d merit steps), max diff %.2e, "
              "Phi %.10g vs %.10g\n", ref.iterations, ref.merit_steps, sol.iterations, sol.merit_steps, d, ref.objective,
              sol.objective);
  EXPECT_TRUE(sol.converged);
  EXPECT_LT(sol.max_residual, 1e-9);
  EXPECT_GT(sol.merit_steps, 0);
  EXPECT_LE(sol.iterations, 40);
  EXPECT_LT(sol.objective, ref.objective - 1e-4);
}

// A mesh with its vertex and face order shuffled; each triangle keeps its corner order (so the
// face bases and the per-face cross angles are the same).
struct Shuffled {
  test::ChartMesh cm;
  std::vector<int> new_vertex;  // old vertex id -> new id
  std::vector<int> new_face;    // old face id -> new id
};

Shuffled shuffle(const test::ChartMesh& in, unsigned seed) {
  const int nv = in.mesh.num_vertices(), nf = static_cast<int>(in.mesh.triangles.rows());
  Shuffled s;
  s.new_vertex.resize(nv);
  s.new_face.resize(nf);
  std::iota(s.new_vertex.begin(), s.new_vertex.end(), 0);
  std::iota(s.new_face.begin(), s.new_face.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(s.new_vertex.begin(), s.new_vertex.end(), rng);
  std::shuffle(s.new_face.begin(), s.new_face.end(), rng);
  s.cm.mesh.vertices.resize(nv, 3);
  s.cm.mesh.triangles.resize(nf, 3);
  s.cm.face_chart.resize(nf);
  for (int v = 0; v < nv; ++v) s.cm.mesh.vertices.row(s.new_vertex[v]) = in.mesh.vertices.row(v);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) s.cm.mesh.triangles(s.new_face[f], k) = s.new_vertex[in.mesh.triangles(f, k)];
    s.cm.face_chart[s.new_face[f]] = in.face_chart[f];
  }
  return s;
}

struct Problem {
  core::HalfedgeMesh topo;
  core::Geometry geom;
  FrameField field;
  std::vector<char> constrained;
  RspSolution sol;
};

// Reference frame from a per-face 3D axis (BFS-labelled from seed_face), then the default solve.
template <class Axis>
Problem solve(const test::ChartMesh& cm, Axis axis, bool constrain_boundary, int seed_face,
              const RspOptions& options = {}) {
  Problem p;
  p.topo = core::HalfedgeMesh(cm.mesh.triangles, cm.mesh.num_vertices());
  p.geom = core::compute_geometry(cm.mesh, p.topo);
  std::vector<double> xi(p.topo.num_faces());
  for (int f = 0; f < p.topo.num_faces(); ++f) xi[f] = p.geom.angle_in_face(f, axis(cm.face_chart[f]));
  p.constrained.assign(p.topo.num_edges(), 0);
  if (constrain_boundary)
    for (int e = 0; e < p.topo.num_edges(); ++e) p.constrained[e] = p.topo.is_boundary_edge(e);
  p.field = stages::build_reference_frame(p.topo, p.geom, xi, p.constrained, seed_face);
  p.sol = stages::solve_rsp(p.topo, p.geom, p.field, p.constrained, options);
  return p;
}

// Compares a solve with the solve of a shuffled copy: u per vertex, theta per face and the corner
// values s_c v_i in the frame of each face's representative (a representative rotated by an odd
// number of quarter turns swaps X1 and X2, i.e. flips the sign of v: RSP_MATH 3.4).
template <class Axis>
void expect_order_independent(const test::ChartMesh& cm, Axis axis, bool constrain_boundary, const char* name) {
  const Problem a = solve(cm, axis, constrain_boundary, 0);
  for (unsigned seed : {1u, 2u}) {
    const Shuffled sh = shuffle(cm, seed);
    const Problem b = solve(sh.cm, axis, constrain_boundary, sh.new_face[0]);
    ASSERT_TRUE(a.sol.converged && b.sol.converged);
    EXPECT_GT(a.sol.iterations, 2) << name;
    EXPECT_EQ(a.sol.iterations, b.sol.iterations) << name;
    EXPECT_EQ(a.sol.num_residual_rows, b.sol.num_residual_rows) << name;
    EXPECT_EQ(a.field.cones.size(), b.field.cones.size()) << name;
    std::vector<int> cones_a;
    for (int v : a.field.cones) cones_a.push_back(sh.new_vertex[v]);
    std::sort(cones_a.begin(), cones_a.end());
    EXPECT_EQ(cones_a, b.field.cones) << name;
    double du = 0, dv = 0, dt = 0;
    const int nf = a.topo.num_faces();
    for (int f = 0; f < nf; ++f) {
      const int g = sh.new_face[f];
      const long k = std::lround((b.field.face_angle[g] - a.field.face_angle[f]) / (M_PI / 2));
      const double flip = k % 2 ? -1.0 : 1.0;
      dt = std::max(dt, std::abs(a.sol.theta[f] - b.sol.theta[g]));
      for (int c = 0; c < 3; ++c) {
        const int va = a.topo.from(3 * f + c), vb = b.topo.from(3 * g + c);
        ASSERT_EQ(sh.new_vertex[va], vb);
        du = std::max(du, std::abs(a.sol.u[va] - b.sol.u[vb]));
        dv = std::max(dv, std::abs(a.field.corner_sign[3 * f + c] * a.sol.v[va] -
                                   flip * b.field.corner_sign[3 * g + c] * b.sol.v[vb]));
      }
    }
    std::printf("  %s, shuffle %u: %d vs %d its, max diff u %.1e, corner v %.1e, theta %.1e\n", name, seed,
                a.sol.iterations, b.sol.iterations, du, dv, dt);
    EXPECT_LT(du, 1e-8) << name;
    EXPECT_LT(dv, 1e-8) << name;
    EXPECT_LT(dt, 1e-8) << name;
  }
}

TEST(RspConvergence, VertexAndFaceOrderIndependenceClosedGaugeCase) {
  // Spherified cube: closed, no fixed face (the gauge-singular case of issue 8), 8 cones.
  const auto axis = [](int chart) { return test::spherified_cube_axes(chart)[0]; };
  expect_order_independent(test::spherified_cube_mesh(5), axis, false, "spherified cube");
  // Why v is pinned at odd cones: without it the sign cut around each of the 8 odd cones follows the
  // corner numbering, and the shuffled copy is a different discrete problem (measured max|du| ~ 2e-2).
  RspOptions free_cones;
  free_cones.pin_odd_cones = false;
  const test::ChartMesh cm = test::spherified_cube_mesh(5);
  const Problem a = solve(cm, axis, false, 0, free_cones);
  const Shuffled sh = shuffle(cm, 1);
  const Problem b = solve(sh.cm, axis, false, sh.new_face[0], free_cones);
  double du = 0;
  for (int v = 0; v < a.topo.num_vertices(); ++v) du = std::max(du, std::abs(a.sol.u[v] - b.sol.u[sh.new_vertex[v]]));
  EXPECT_GT(du, 1e-4);
  EXPECT_GT(std::abs(a.sol.objective - b.sol.objective), 1e-7);
}

TEST(RspConvergence, VertexAndFaceOrderIndependenceAlignedBoundary) {
  // Cube corner with its boundary aligned (fixed theta rows) and a cone at the corner.
  // Cube corner, boundary aligned (fixed theta rows), the cross field of test_rsp's cube_setup
  // rotated by a wave psi (so the zero start is not already the solution).
  const test::ChartMesh cm = test::cube_corner_mesh(6);
  const auto cc = test::circumcenters(cm.mesh);
  std::vector<core::Vec3> axis(cm.face_chart.size());
  for (size_t f = 0; f < axis.size(); ++f) {
    const auto ax = test::cube_chart_axes(cm.face_chart[f]);
    const double psi = 0.25 * std::sin(3 * cc[f].x() + 2 * cc[f].y() + cc[f].z());
    axis[f] = std::cos(psi) * ax[0] + std::sin(psi) * ax[1];
  }
  // solve() looks the axis up by face_chart: give every face its own chart id.
  test::ChartMesh own = cm;
  std::iota(own.face_chart.begin(), own.face_chart.end(), 0);
  expect_order_independent(own, [&axis](int f) { return axis[f]; }, true, "cube corner");
}

}  // namespace
}  // namespace rsp
