// Right-preconditioned restarted GMRES (Saad, "Iterative Methods for Sparse Linear Systems",
// Alg. 9.5) for the rsp KKT system: k x = b with a preconditioner p ~ k^{-1} (a factorization of a
// regularized or older KKT matrix, RSP_MATH 5.3). The stopping test is on the true residual
// ||k x - b|| / ||b||, recomputed at each restart.
#pragma once
#include <Eigen/Core>
#include <functional>

#include "core/sparse_solver.h"

namespace rsp::stages::rsp_detail {

struct GmresResult {
  double relative_residual = 0;  // final ||k x - b|| / ||b|| (true residual)
  int iterations = 0;            // preconditioner applications
  bool converged = false;
};

// x holds the start (e.g. p b) on entry and the result on exit. Stops at relative residual
// `tolerance`, after `max_iterations` preconditioner applications, or when a restart cycle does not
// reduce the true residual (stall).
GmresResult gmres_solve(const core::SparseMatrix& k, const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& p,
                        const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance, int max_iterations,
                        int restart = 30);

}  // namespace rsp::stages::rsp_detail
