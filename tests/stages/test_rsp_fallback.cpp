// Globalization fallbacks of the rsp Newton solve (issues 3 and 8): the inertia test is free when the
// Newton steps pass it (the Schur path's own Cholesky at shift 0), the fallbacks stay unused on spot,
// and a solve without progress ends early with a "no progress" stage error instead of max_iterations
// slow iterations (RspOptions::stall_stop_iterations).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/load/load_stage.h"
#include "stages/rsp/rsp_kkt_solver.h"
#include "stages/rsp/rsp_solver.h"
#include "rsp_cube_case.h"

namespace rsp {
namespace {

using stages::RspOptions;
using stages::RspSolution;

using rsp::testing::CubeCase;
using rsp::testing::make_cube;

// The session-4 solver: no inertia test, no inertia fallback, no second-order correction, multipliers
// stepped by t, no early stop.
RspOptions session4_options() {
  RspOptions o;
  o.inertia_correction = o.inertia_fallback = o.second_order_correction = o.full_dual_step = false;
  o.stall_stop_iterations = 0;
  return o;
}

TEST(RspFallback, InertiaTestIsFreeWhenTheNewtonStepsPassIt) {
  // Issue 3: the inertia test used to be a second Cholesky at diagonal shift 1e-10, which made GMRES
  // need ~27 iterations per solve instead of 1 (M6: 1.8 -> 4.4 s CPU). Now it is the default solve's
  // own factorization: with the test on and off, the solve takes the same steps with the same number
  // of factorizations and Krylov iterations.
  const CubeCase s = make_cube(8);
  auto& tot = stages::rsp_detail::kkt_solver_totals();
  RspOptions off;
  off.inertia_correction = false;
  const stages::rsp_detail::KktSolverTotals t0 = tot;
  const RspSolution a = stages::solve_rsp(s.topo, s.geom, s.field, {}, off);
  const stages::rsp_detail::KktSolverTotals t1 = tot;
  RspOptions on;
  on.inertia_correction = true;
  const RspSolution b = stages::solve_rsp(s.topo, s.geom, s.field, {}, on);
  const stages::rsp_detail::KktSolverTotals t2 = tot;
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_EQ(b.iterations, a.iterations);
  EXPECT_EQ(b.inertia_corrections, 0);
  EXPECT_EQ(b.merit_steps, 0);
  EXPECT_EQ(b.globalization, "authors' step rule");
  EXPECT_EQ(t2.factorizations - t1.factorizations, t1.factorizations - t0.factorizations);
  EXPECT_EQ(t2.krylov_iterations - t1.krylov_iterations, t1.krylov_iterations - t0.krylov_iterations);
  EXPECT_EQ(t2.solves - t1.solves, t1.solves - t0.solves);
  double diff = 0;
  for (size_t i = 0; i < a.u.size(); ++i) diff = std::max({diff, std::abs(a.u[i] - b.u[i]), std::abs(a.v[i] - b.v[i])});
  for (size_t f = 0; f < a.theta.size(); ++f) diff = std::max(diff, std::abs(a.theta[f] - b.theta[f]));
  EXPECT_EQ(diff, 0.0);  // identical steps, bit for bit
  std::printf("  cube: %d its, %d factorizations, %d Krylov its with and without the inertia test\n", b.iterations,
              t2.factorizations - t1.factorizations, t2.krylov_iterations - t1.krylov_iterations);
}

TEST(RspFallback, SpotZeroStartUsesNoFallbackAndKeepsItsIterations) {
  // Issue 8: on spot (zero start, gauge-singular closed case) the default solve takes the authors'
  // steps only, in the same iterations as the session-4 solver (8 measured), to the same solution.
  std::string path = std::string(RSP_SHARED_DATA_DIR) + "/spot.obj";
  if (!std::filesystem::exists(path)) path = std::string(RSP_SOURCE_DIR) + "/examples/spot.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const stages::LoadResult loaded = stages::load_mesh(path);
  const stages::FeatureMesh fm = stages::detect_features(loaded.mesh);
  const stages::FrameField field = stages::compute_frame_field(fm);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  const RspSolution now = stages::solve_rsp(topo, geom, field, fm.edge_constrained, RspOptions{});
  const RspSolution old = stages::solve_rsp(topo, geom, field, fm.edge_constrained, session4_options());
  ASSERT_TRUE(now.converged && old.converged);
  EXPECT_LT(now.max_residual, 1e-9);
  EXPECT_EQ(now.iterations, old.iterations);
  EXPECT_LE(now.iterations, 10);
  EXPECT_EQ(now.merit_steps, 0);
  EXPECT_EQ(now.inertia_corrections, 0);
  EXPECT_EQ(now.inertia_steps, 0);
  EXPECT_EQ(now.inertia_fallback_iteration, 0);
  EXPECT_EQ(now.second_order_corrections, 0);
  EXPECT_EQ(now.globalization, "authors' step rule");
  double diff = 0;
  for (size_t i = 0; i < now.u.size(); ++i) diff = std::max({diff, std::abs(now.u[i] - old.u[i]), std::abs(now.v[i] - old.v[i])});
  EXPECT_LT(diff, 1e-9);
}

TEST(RspFallback, HopelessSolveStopsEarlyWithNoProgressError) {
  // A solve that cannot progress ends with a "no progress" stage error after stall_stop_iterations
  // iterations without halving ||r||_2 instead of running to max_iterations. Here: the authors' rule
  // alone (no merit fallback, so no fallback is left) from a random u, v start on the cube, where it
  // crawls at t ~ 1e-2 (||r||_2 falls by ~1% per iteration).
  const CubeCase s = make_cube(6);
  const std::vector<double> x0 = rsp::testing::random_uv_start(s, 7);
  RspOptions o;
  o.merit_fallback = false;
  o.stall_stop_iterations = 5;
  o.throw_on_failure = false;
  const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, x0);
  std::printf("  cube random start, authors' rule only: %d its, %s\n", sol.iterations, sol.failure.c_str());
  if (sol.converged) GTEST_SKIP() << "the authors' rule converged from this start (" << sol.iterations << " its)";
  EXPECT_NE(sol.failure.find("no progress"), std::string::npos) << sol.failure;
  EXPECT_NE(sol.failure.find("worst row"), std::string::npos) << sol.failure;
  EXPECT_LT(sol.iterations, 40);
  ASSERT_EQ(static_cast<int>(sol.log.size()), sol.iterations);
  // The rule: ||r||_2 over the last 5 iterations never fell below half its best value before them.
  double before = 1e300, recent = 1e300;
  for (int q = 0; q < sol.iterations; ++q) {
    double& best = q < sol.iterations - 5 ? before : recent;
    best = std::min(best, sol.log[q].kkt_residual);
  }
  EXPECT_GT(recent, 0.5 * before);
  // With throw_on_failure (the pipeline's setting) the same stop is a stage_failed error.
  o.throw_on_failure = true;
  try {
    stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, x0);
    FAIL() << "expected a stage error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("no progress"), std::string::npos) << e.what();
  }
}

TEST(RspFallback, CowConvergesWithTheInertiaCorrectedSteps) {
  // Issue 8: on cow (5.8k faces, 147 cones) Newton steps fail the inertia test (H indefinite on
  // ker [J; A]: they head for a saddle). The session-4 solver took them and ended after 200 its at
  // max|G| 2.4e-3 (17.6 s CPU, measured with rsp_census --session4); with inertia_correction (off by
  // default, see rsp_options.h) the one that raises max|G| is replaced by an inertia-corrected merit
  // step and the solve converges (measured 33 its, 4.1 s CPU). The default's first attempt stops early
  // ("no progress", 59 its); since session 6 the default then restarts with these steps (inertia_restart).
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/cow.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const stages::LoadResult loaded = stages::load_mesh(path);
  const stages::FeatureMesh fm = stages::detect_features(loaded.mesh);
  const stages::FrameField field = stages::compute_frame_field(fm);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  RspOptions o;
  o.throw_on_failure = false;
  o.inertia_correction = true;
  const RspSolution sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, o);
  std::printf("  cow: %d its, %s\n", sol.iterations, sol.globalization.c_str());
  ASSERT_TRUE(sol.converged) << sol.failure;
  EXPECT_LT(sol.max_residual, 1e-9);
  EXPECT_GT(sol.inertia_corrections, 0);
  EXPECT_GT(sol.merit_steps, 0);
  EXPECT_LE(sol.iterations, 60);
  EXPECT_NE(sol.globalization.find("inertia-corrected"), std::string::npos) << sol.globalization;
}

}  // namespace
}  // namespace rsp
