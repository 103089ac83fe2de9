// Equality-constrained SPD quadratic program  min 1/2 y^T M y - b^T y  s.t.  D y = e  (few rows D),
// the part of the integrate constraints that core::VariableReducer leaves to a solver (integrate.cpp).
// Few rows (<= schur_max_rows): Schur complement on a CHOLMOD factorization of M,
//   S = D M^-1 D^T (dense, rank-revealing COD: dependent consistent rows are fine), then
// iterative refinement of the full KKT residual until D y = e holds to round-off.
// Many rows: KKT [M D^T; D -delta I] with core::SparseSolver(general), refined against delta = 0
// (RSP_MATH 6.3). M must be SPD. Throws Error(stage_failed) when the constraints cannot be met
// (inconsistent rows) or a factorization fails.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/sparse_solver.h"

namespace rsp::stages {

struct ConstrainedSolveStats {
  int refinement_steps = 0;
  double constraint_residual = 0.0;  // max |D y - e| after refinement
  bool used_kkt = false;             // true: KKT path, false: Schur (or unconstrained)
};

Eigen::VectorXd solve_constrained_spd(const core::SparseMatrix& m, const Eigen::VectorXd& b,
                                      const core::SparseMatrix& d, const Eigen::VectorXd& e,
                                      ConstrainedSolveStats* stats = nullptr, int schur_max_rows = 160);

}  // namespace rsp::stages
