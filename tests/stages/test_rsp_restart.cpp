// Restart policy of the rsp solve (RspOptions::inertia_restart, issue 8): a solve that fails with the
// default (plain) Newton steps is restarted once from the same initial x with every step inertia-tested
// (RspOptions::inertia_correction); a solve that converges at once is untouched; the restart has its
// own no-progress stop, so a hopeless case ends after two bounded attempts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "stages/frame_field/reference_frame.h"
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
using rsp::testing::random_uv_start;

TEST(RspRestart, FailedDefaultSolveConvergesInTheInertiaCorrectedRestart) {
  // Cube (n = 4), random start, seed 1: the default steps (merit fallback and its inertia escalation
  // included) stop with "no progress" (measured 66 its); every step inertia-tested from the start
  // converges (24 its). The restart is exactly that second solve: same iterations, same solution.
  const CubeCase s = make_cube(4);
  const std::vector<double> x0 = random_start(s, 1);
  RspOptions off;
  off.inertia_restart = false;
  off.throw_on_failure = false;
  const RspSolution plain = stages::solve_rsp(s.topo, s.geom, s.field, {}, off, {}, x0);
  ASSERT_FALSE(plain.converged) << "the default steps converged from this start (" << plain.iterations << " its)";
  EXPECT_EQ(plain.attempts, 1);
  EXPECT_NE(plain.failure.find("no progress"), std::string::npos) << plain.failure;
  RspOptions corrected = off;
  corrected.inertia_correction = true;
  const RspSolution direct = stages::solve_rsp(s.topo, s.geom, s.field, {}, corrected, {}, x0);
  ASSERT_TRUE(direct.converged) << direct.failure;
  const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, {}, RspOptions{}, {}, x0);  // default: throws on failure
  std::printf("  cube n=4 seed 1: default steps %d its (%s), restart %d its, inertia-corrected from the start %d its\n",
              plain.iterations, plain.converged ? "ok" : "failed", sol.iterations, direct.iterations);
  ASSERT_TRUE(sol.converged);
  EXPECT_LT(sol.max_residual, 1e-9);
  EXPECT_EQ(sol.attempts, 2);
  EXPECT_EQ(sol.first_attempt_iterations, plain.iterations);
  EXPECT_EQ(sol.first_attempt_failure, plain.failure);
  EXPECT_EQ(sol.iterations, direct.iterations);
  EXPECT_EQ(static_cast<int>(sol.log.size()), sol.iterations);  // the log is the converged attempt's
  EXPECT_EQ(sol.inertia_corrections, direct.inertia_corrections);
  EXPECT_EQ(max_difference(sol, direct), 0.0);
  EXPECT_GE(sol.seconds, sol.first_attempt_seconds);
  EXPECT_EQ(sol.globalization.rfind("inertia-corrected restart converged (attempt 2; attempt 1 with the default steps "
                                    "failed after " + std::to_string(plain.iterations) + " iterations",
                                    0),
            0u)
      << sol.globalization;
  EXPECT_NE(sol.globalization.find(direct.globalization), std::string::npos) << sol.globalization;
}

TEST(RspRestart, SolveThatConvergesAtOnceIsUntouched) {
  // Zero start on the cube (n = 6) and a random start that the default steps get through (n = 4,
  // seed 0): restart on or off, the same iterations and the same solution bit for bit, one attempt.
  const CubeCase six = make_cube(6), four = make_cube(4);
  RspOptions off;
  off.inertia_restart = false;
  for (const auto& [c, x0] : {std::make_pair(&six, std::vector<double>{}), std::make_pair(&four, random_start(four, 0))}) {
    const RspSolution a = stages::solve_rsp(c->topo, c->geom, c->field, {}, RspOptions{}, {}, x0);
    const RspSolution b = stages::solve_rsp(c->topo, c->geom, c->field, {}, off, {}, x0);
    ASSERT_TRUE(a.converged);
    EXPECT_EQ(a.attempts, 1);
    EXPECT_EQ(a.first_attempt_iterations, 0);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.globalization, b.globalization);
    EXPECT_EQ(max_difference(a, b), 0.0);
  }
}

TEST(RspRestart, HopelessCaseEndsAfterTwoBoundedAttempts) {
  // Cube (n = 4), random start, seed 9: the default steps stop with "no progress" (measured 67 its)
  // and the inertia-corrected steps alone crawl to max_iterations (200 its). As the restart they stop
  // after stall_stop_iterations without progress in any mode; the error names both attempts.
  const CubeCase s = make_cube(4);
  const std::vector<double> x0 = random_start(s, 9);
  RspOptions o;
  o.throw_on_failure = false;
  o.feasibility_restart = false;  // the two-attempt policy (the third attempt: test_rsp_feasibility_restart.cpp)
  const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, x0);
  std::printf("  cube n=4 seed 9: attempt 1 %d its, attempt 2 %d its: %s\n", sol.first_attempt_iterations, sol.iterations,
              sol.failure.substr(0, 160).c_str());
  ASSERT_FALSE(sol.converged);
  EXPECT_EQ(sol.attempts, 2);
  EXPECT_GT(sol.first_attempt_iterations, 0);
  EXPECT_LT(sol.first_attempt_iterations, o.max_iterations);
  EXPECT_LT(sol.iterations, o.max_iterations);
  EXPECT_EQ(sol.failure.rfind("rsp: both attempts failed; attempt 1 (default steps): rsp: no progress", 0), 0u) << sol.failure;
  EXPECT_NE(sol.failure.find("attempt 2 (restart with inertia_correction): rsp: no progress"), std::string::npos)
      << sol.failure;
  // The stop rule on the restart's log: ||r||_2 of its last 30 iterations never fell below half its
  // best value before them.
  ASSERT_EQ(static_cast<int>(sol.log.size()), sol.iterations);
  const int w = o.stall_stop_iterations;
  ASSERT_GT(sol.iterations, w);
  double before = 1e300, recent = 1e300;
  for (int q = 0; q < sol.iterations; ++q) {
    double& best = q < sol.iterations - w ? before : recent;
    best = std::min(best, sol.log[q].kkt_residual);
  }
  EXPECT_GT(recent, 0.5 * before);
  // Without the restart's stop the same inertia-corrected solve runs to max_iterations (here a cap
  // just beyond the restart's stop; measured 200 of 200 with the default cap).
  RspOptions corrected = o;
  corrected.inertia_correction = true;
  corrected.max_iterations = sol.iterations + 5;
  const RspSolution alone = stages::solve_rsp(s.topo, s.geom, s.field, {}, corrected, {}, x0);
  EXPECT_FALSE(alone.converged);
  EXPECT_EQ(alone.iterations, corrected.max_iterations);
  // With throw_on_failure (the pipeline's setting) it is one stage_failed error.
  o.throw_on_failure = true;
  try {
    stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, x0);
    FAIL() << "expected a stage error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("both attempts failed"), std::string::npos) << e.what();
  }
}

TEST(RspRestart, NoRestartWhenEveryNewtonStepPassedTheInertiaTest) {
  // The restart differs from the first attempt only where a Newton step fails the inertia test (the
  // merit steps do not depend on inertia_correction). Cube (n = 6), random u, v start, the authors'
  // rule alone (as RspFallback.HopelessSolveStopsEarlyWithNoProgressError): every step passes the
  // test, the solve stops with "no progress", and it is not repeated.
  const CubeCase s = make_cube(6);
  const std::vector<double> x0 = random_uv_start(s, 7);
  RspOptions o;
  o.merit_fallback = false;
  o.stall_stop_iterations = 5;
  o.throw_on_failure = false;
  const RspSolution sol = stages::solve_rsp(s.topo, s.geom, s.field, {}, o, {}, x0);
  ASSERT_FALSE(sol.converged);
  EXPECT_EQ(sol.attempts, 1);
  EXPECT_EQ(sol.newton_steps_not_passing_inertia, 0);
  EXPECT_EQ(sol.first_attempt_iterations, 0);
  EXPECT_EQ(sol.failure.rfind("rsp: no progress", 0), 0u) << sol.failure;
  EXPECT_NE(sol.globalization.find("no inertia-corrected restart: every Newton step passed the inertia test"),
            std::string::npos)
      << sol.globalization;
  // The restart it skips would indeed repeat the steps: inertia_correction on gives the same solve.
  RspOptions corrected = o;
  corrected.inertia_correction = true;
  const RspSolution again = stages::solve_rsp(s.topo, s.geom, s.field, {}, corrected, {}, x0);
  EXPECT_EQ(again.iterations, sol.iterations);
  EXPECT_EQ(max_difference(again, sol), 0.0);
  // And in the seed-1 case of the first test the failed attempt did have such steps.
  const CubeCase four = make_cube(4);
  RspOptions off;
  off.inertia_restart = false;
  off.throw_on_failure = false;
  EXPECT_GT(stages::solve_rsp(four.topo, four.geom, four.field, {}, off, {}, random_start(four, 1))
                .newton_steps_not_passing_inertia,
            0);
}

}  // namespace
}  // namespace rsp
