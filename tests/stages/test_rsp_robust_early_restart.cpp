// Early restart of the rsp solve (RspOptions::early_restart, issues 3 and 8): when the authors' step
// rule stalls while its Newton steps blow up (|dx|_inf grown 3x per iteration over stall_iterations
// iterations: nearly dependent linearized constraints, M4 / M8 / mambo_S1_evocube), the first attempt
// ends at once and the inertia-corrected restart begins, instead of the merit fallback crawling to
// its 30-iteration no-progress stop. Solves without that pattern are untouched.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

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

TEST(RspRobustEarlyRestart, BlownUpFirstAttemptHandsOverEarlyAndTheRestartIsUnchanged) {
  // Cube (n = 4), random start seed 4 (survey of seeds 1-12, session 7): the authors' rule stalls while
  // its Newton steps blow up; the merit fallback then makes no progress. With early_restart the first
  // attempt stops after a 10-iteration no-progress window (measured 39 its) instead of 30 (59 its);
  // the restart starts from the same initial x, so it is the same solve either way.
  const CubeCase s = make_cube(4);
  RspOptions on, off;
  on.throw_on_failure = off.throw_on_failure = false;
  off.early_restart = false;
  // The two-attempt policy (both fail here; the third attempt: test_rsp_feasibility_restart.cpp).
  on.feasibility_restart = off.feasibility_restart = false;
  const RspSolution a = stages::solve_rsp(s.topo, s.geom, s.field, {}, on, {}, random_start(s, 4));
  const RspSolution b = stages::solve_rsp(s.topo, s.geom, s.field, {}, off, {}, random_start(s, 4));
  std::printf("  cube n=4 seed 4: attempt 1 %d its (early restart) vs %d its; restart %d / %d its\n",
              a.first_attempt_iterations, b.first_attempt_iterations, a.iterations, b.iterations);
  ASSERT_EQ(a.attempts, 2);
  ASSERT_EQ(b.attempts, 2);
  EXPECT_EQ(b.first_attempt_failure.find("shortened"), std::string::npos);
  EXPECT_NE(b.first_attempt_failure.find("no fallback left to engage"), std::string::npos) << b.first_attempt_failure;
  // The early stop names the blow-up and the shortened window.
  EXPECT_NE(a.first_attempt_failure.find("over the last 10 Newton iterations"), std::string::npos) << a.first_attempt_failure;
  EXPECT_NE(a.first_attempt_failure.find("the Newton steps blew up while the authors' rule stalled at iteration"),
            std::string::npos)
      << a.first_attempt_failure;
  EXPECT_NE(a.first_attempt_failure.find(": early restart"), std::string::npos) << a.first_attempt_failure;
  EXPECT_LE(a.first_attempt_iterations + 10, b.first_attempt_iterations);
  // Same restart: iterations, outcome and iterate bit for bit.
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(max_difference(a, b), 0.0);
  EXPECT_EQ(a.max_residual, b.max_residual);
}

TEST(RspRobustEarlyRestart, SolvesWithoutTheBlowUpAreUntouched) {
  // Zero start (n = 4 and 6) and random starts that converge in the first attempt (seeds 3, 5), and
  // seed 1, whose first attempt fails without the blow-up pattern (66 its, restart 24 its): early_restart
  // on and off give the same solve bit for bit.
  const CubeCase four = make_cube(4), six = make_cube(6);
  struct Case {
    const CubeCase* c;
    std::vector<double> x0;
    int attempts;
  };
  const std::vector<Case> cases = {{&four, {}, 1}, {&six, {}, 1}, {&four, random_start(four, 3), 1},
                                   {&four, random_start(four, 5), 1}, {&four, random_start(four, 1), 2}};
  for (const Case& k : cases) {
    RspOptions on, off;
    on.throw_on_failure = off.throw_on_failure = false;
    off.early_restart = false;
    const RspSolution a = stages::solve_rsp(k.c->topo, k.c->geom, k.c->field, {}, on, {}, k.x0);
    const RspSolution b = stages::solve_rsp(k.c->topo, k.c->geom, k.c->field, {}, off, {}, k.x0);
    ASSERT_TRUE(a.converged) << a.failure;
    EXPECT_LT(a.max_residual, 1e-9);
    EXPECT_EQ(a.attempts, k.attempts);
    EXPECT_EQ(a.attempts, b.attempts);
    EXPECT_EQ(a.first_attempt_iterations, b.first_attempt_iterations);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.globalization, b.globalization);
    EXPECT_EQ(max_difference(a, b), 0.0);
  }
}

}  // namespace
}  // namespace rsp
