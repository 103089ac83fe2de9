// Linear solves of the greedy rounding (greedy_rounding.cpp): the minimizer y of the quadratic
// energy 1/2 x^T A x - b^T x over the affine space x = T y + x0 of a VariableReducer (y = its free
// variables). An attempt solves 25-50 such systems whose reducers only eliminate more variables
// (each rounded batch). ReducedSolver orders the first one with nested dissection (less fill than AMD
// on these seam-coupled systems: stanford-bunny 4k 2.8M against 3.9M nnz(L)) and reuses that pivot
// order, restricted to the variables still free, for the later ones (any symmetric permutation is a
// valid Cholesky order) while its symbolic fill stays within 5% of the last fresh ordering's; rounded
// cut translations merge the two sides of a cut and the old order then fills more, so it orders afresh.
// Measured on one bunny attempt (43 solves, CPU): 10.7 s -> 8.8 s of solver time.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/sparse_solver.h"

namespace rsp::quantize {

// One solve with a fresh ordering (no state).
Eigen::VectorXd solve_reduced(const core::SparseMatrix& a, const Eigen::VectorXd& b, const core::SparseMatrix& t,
                              const Eigen::VectorXd& x0);

struct ReducedSolveStats {
  int solves = 0;
  int fresh_orderings = 0;     // solves that computed a new fill-reducing ordering
  int reorderings = 0;         // ... of which because the reused order had too much fill
  double nnz_factor_first = 0;  // nnz(L) of the first solve, and of the last one
  double nnz_factor_last = 0;
  double seconds_assemble = 0;  // T^T A T and the right-hand side (process CPU)
  double seconds_analyze = 0;   // symbolic analysis (with the ordering when fresh)
  double seconds_factor = 0;    // numeric factorization
  double seconds_solve = 0;     // triangular solves
};

class ReducedSolver {
 public:
  // reuse_ordering = false: every solve orders afresh (the old solve_reduced).
  explicit ReducedSolver(bool reuse_ordering = true) : reuse_(reuse_ordering) {}
  // With RSP_QUANTIZE_SOLVE_LOG set, logs the stats (a benchmark knob, not a config key).
  ~ReducedSolver();
  ReducedSolver(const ReducedSolver&) = delete;
  ReducedSolver& operator=(const ReducedSolver&) = delete;
  // free_variables[j]: the variable of column j of t (VariableReducer::free_variables()). The ordering is
  // reused when every free variable was free at the solve that computed it; else a fresh one is made.
  Eigen::VectorXd solve(const core::SparseMatrix& a, const Eigen::VectorXd& b, const core::SparseMatrix& t,
                        const Eigen::VectorXd& x0, const std::vector<int>& free_variables);
  const ReducedSolveStats& stats() const { return stats_; }

 private:
  bool reuse_;
  std::vector<int> rank_;  // per variable: position in the stored pivot order (-1: not in it)
  double fresh_nnz_ = 0;   // nnz(L) of the stored order's own (fresh) factorization
  ReducedSolveStats stats_;
};

}  // namespace rsp::quantize
