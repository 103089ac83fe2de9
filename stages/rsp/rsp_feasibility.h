// Gauss-Newton projection onto the constraint set G(x) = 0, A x = b of the rsp solve (issues 3, 8):
// the start of the feasibility restart (RspOptions::feasibility_restart).
// Levenberg-Marquardt with minimum-norm steps dx = -C^T (C C^T + mu I)^{-1} r, r = [G(x); A x - b],
// C = [J; A]: each step changes x as little as possible, so the projection keeps the initial x where
// the constraints allow it. mu starts at 1e-6, is divided by 10 after an accepted step (||r||_2
// decreased) and multiplied by 10 after a rejected one (MAMBO M8 from the zero start: max|G| 0.78 ->
// 9e-16 in 7 steps, session 8 rsp note).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "stages/rsp/rsp_integrability.h"
#include "stages/rsp/rsp_kkt_problem.h"

namespace rsp::stages::rsp_detail {

struct FeasibilityResult {
  int steps = 0;              // accepted Gauss-Newton steps
  double initial_max = 0;     // max |r| before
  double final_max = 0;       // max |r| after
  bool reached = false;       // final_max <= tolerance
};

// Projects x in place (at most max_steps accepted steps, stop at max |r| <= tolerance or when no mu
// up to 1e20 decreases ||r||_2).
FeasibilityResult project_onto_constraints(const IntegrabilitySystem& sys, const std::vector<LinearRow>& lin,
                                           Eigen::VectorXd& x, int max_steps, double tolerance);

}  // namespace rsp::stages::rsp_detail
