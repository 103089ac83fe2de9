// rsp feasibility restart (RspOptions::feasibility_restart, issues 3 and 8): after the default attempt
// and the inertia-corrected restart have failed, a third attempt from the Gauss-Newton projection of
// the initial x onto the constraints (stages/rsp/rsp_feasibility.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "stages/rsp/rsp_feasibility.h"
#include "stages/rsp/rsp_integrability.h"
#include "stages/rsp/rsp_solver.h"
#include "rsp_cube_case.h"

namespace rsp {
namespace {

using stages::RspOptions;
using stages::RspSolution;
using rsp::testing::CubeCase;
using rsp::testing::make_cube;
using rsp::testing::max_difference;
using rsp::testing::random_start;

// Max difference over u, v and theta (theta mod 2 pi) of two solutions on the same mesh.
double max_difference_mod_2pi(const RspSolution& s, const RspSolution& ref) {
  double d = 0;
  for (size_t i = 0; i < ref.u.size(); ++i) d = std::max({d, std::abs(s.u[i] - ref.u[i]), std::abs(s.v[i] - ref.v[i])});
  for (size_t f = 0; f < ref.theta.size(); ++f) d = std::max(d, std::abs(core::wrap_angle(s.theta[f] - ref.theta[f])));
  return d;
}

TEST(RspFeasibilityRestart, ProjectionReachesTheConstraintsWithSmallSteps) {
  // Cube (n = 4), random start seed 2 (u, v, theta in [-1, 1]): max|G| of the start is O(1); the
  // minimum-norm Gauss-Newton steps reach G = 0 to rounding in a few steps (measured 8).
  const CubeCase s = make_cube(4);
  const stages::IntegrabilitySystem sys(s.topo, s.geom, s.field,
                                        stages::rsp_residual_edges(s.topo, {}, stages::RspBoundaryMode::aligned));
  const std::vector<double> start = random_start(s, 2);
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(start.data(), static_cast<int>(start.size()));
  const Eigen::VectorXd x_start = x;
  Eigen::VectorXd g0;
  sys.residual(x, g0);
  const stages::rsp_detail::FeasibilityResult r = stages::rsp_detail::project_onto_constraints(sys, {}, x, 30, 1e-12);
  Eigen::VectorXd g;
  sys.residual(x, g);
  std::printf("  cube n=4 seed 2: max|G| %.3e -> %.3e in %d steps, |x - x0|_inf %.3f\n", r.initial_max, r.final_max,
              r.steps, (x - x_start).cwiseAbs().maxCoeff());
  EXPECT_GT(g0.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_DOUBLE_EQ(r.initial_max, g0.cwiseAbs().maxCoeff());
  EXPECT_TRUE(r.reached);
  EXPECT_LE(r.steps, 12);
  EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-12);
  // The reported residual is the returned x's (its Jacobian path may round differently: 6e-18 seen).
  EXPECT_NEAR(r.final_max, g.cwiseAbs().maxCoeff(), 1e-15);
  // Linear rows are met too: theta_0 = 0.25 as an extra row.
  stages::rsp_detail::LinearRow row;
  const int theta0 = 2 * s.topo.num_vertices();
  row.coeffs = {{theta0, 1.0}};
  row.rhs = 0.25;
  Eigen::VectorXd y = x_start;
  const auto r2 = stages::rsp_detail::project_onto_constraints(sys, {row}, y, 30, 1e-12);
  EXPECT_TRUE(r2.reached);
  EXPECT_NEAR(y[theta0], 0.25, 1e-12);
}

TEST(RspFeasibilityRestart, ConvergesToTheZeroStartSolutionWhereBothAttemptsFail) {
  // Cube (n = 4), random starts seeds 2 and 11: the default attempt and the inertia-corrected restart
  // both stop with "no progress" (measured 126 / 82 its together); the feasibility restart converges
  // (43 / 19 its) to the zero start's solution.
  const CubeCase s = make_cube(4);
  RspOptions o;
  o.throw_on_failure = false;
  const RspSolution zero = stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, {});
  ASSERT_TRUE(zero.converged);
  for (unsigned seed : {2u, 11u}) {
    RspOptions off = o;
    off.feasibility_restart = false;
    const RspSolution two = stages::solve_rsp(s.topo, s.geom, s.field, {}, off, {}, random_start(s, seed));
    const RspSolution three = stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, random_start(s, seed));
    const double d = max_difference_mod_2pi(three, zero);
    std::printf("  cube n=4 seed %u: without: converged %d, %d attempts; with: converged %d, attempt %d, %d its after "
                "%d, projection %d steps, Phi %.10f vs %.10f, max diff %.2e\n",
                seed, two.converged, two.attempts, three.converged, three.attempts, three.iterations,
                three.earlier_attempts_iterations, three.feasibility_steps, three.objective, zero.objective, d);
    EXPECT_FALSE(two.converged);
    EXPECT_EQ(two.attempts, 2);
    EXPECT_EQ(two.feasibility_steps, 0);
    ASSERT_TRUE(three.converged) << three.failure;
    EXPECT_EQ(three.attempts, 3);
    EXPECT_LT(three.max_residual, 1e-9);
    EXPECT_GT(three.feasibility_steps, 0);
    EXPECT_LT(three.feasibility_start_residual, 1e-11);
    // The earlier attempts are the same solves as without the option.
    EXPECT_EQ(three.earlier_attempts_iterations, two.iterations + two.first_attempt_iterations);
    EXPECT_EQ(three.first_attempt_iterations, two.first_attempt_iterations);
    EXPECT_NE(three.globalization.find("feasibility restart converged (attempt 3"), std::string::npos)
        << three.globalization;
    EXPECT_NEAR(three.objective, zero.objective, 1e-9);
    EXPECT_LT(d, 1e-6);
  }
}

TEST(RspFeasibilityRestart, SolvesThatConvergeEarlierAreUnchanged) {
  // Zero start (1 attempt) and seed 1 (converges in the inertia-corrected restart, 2 attempts): the
  // option changes nothing, bit for bit.
  const CubeCase s = make_cube(4);
  for (const std::vector<double>& x0 : {std::vector<double>{}, random_start(s, 1)}) {
    RspOptions on, off;
    on.throw_on_failure = off.throw_on_failure = false;
    off.feasibility_restart = false;
    const RspSolution a = stages::solve_rsp(s.topo, s.geom, s.field, {}, on, {}, x0);
    const RspSolution b = stages::solve_rsp(s.topo, s.geom, s.field, {}, off, {}, x0);
    ASSERT_TRUE(a.converged) << a.failure;
    EXPECT_EQ(a.attempts, x0.empty() ? 1 : 2);
    EXPECT_EQ(a.attempts, b.attempts);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.feasibility_steps, 0);
    EXPECT_EQ(a.globalization, b.globalization);
    EXPECT_EQ(max_difference(a, b), 0.0);
  }
}

TEST(RspFeasibilityRestart, ThreeFailedAttemptsAreOneStageError) {
  // Cube (n = 4), seed 9 (RspRestart.HopelessCaseEndsAfterTwoBoundedAttempts): the third attempt
  // fails too (measured 45 its, Phi 0.77); the error names all three
  // (the first two as before, so the message still starts with them).
  const CubeCase s = make_cube(4);
  RspOptions o;
  o.throw_on_failure = false;
  const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, random_start(s, 9));
  ASSERT_FALSE(sol.converged);
  EXPECT_EQ(sol.attempts, 3);
  EXPECT_LT(sol.iterations, o.max_iterations);
  EXPECT_EQ(sol.failure.rfind("rsp: both attempts failed; attempt 1 (default steps): rsp: no progress", 0), 0u)
      << sol.failure;
  EXPECT_NE(sol.failure.find("; then attempt 3 (feasibility restart from a Gauss-Newton projection) failed too: rsp: "),
            std::string::npos)
      << sol.failure;
  o.throw_on_failure = true;
  try {
    stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, random_start(s, 9));
    FAIL() << "expected a stage error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("then attempt 3 (feasibility restart"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp
