// Linear solves of the rsp Newton-KKT system (RSP_MATH 5.3 "Factorization"): LDL^T of the
// quasi-definite regularization (-dc on the dual diagonal) with iterative refinement against the
// true KKT matrix; sparse LU (UMFPACK / SparseLU) when refinement does not reach the tolerance.
// Symbolic analysis once per pattern; numeric refactorization per Newton iteration.
#pragma once
#include <Eigen/Core>
#include <string>

#include "core/sparse_solver.h"
#include "stages/rsp/rsp_kkt_problem.h"

namespace rsp::stages::rsp_detail {

class KktSolver {
 public:
  KktSolver();
  // Solves k d = b, where k is the KKT matrix just assembled in `kkt` (kkt.assemble()).
  // `context` (iteration and residuals) goes into the error message when the solve fails.
  VectorXd solve(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, const std::string& context);
  int lu_fallbacks() const { return lu_fallbacks_; }
  // Backends used so far, e.g. "cholmod" or "cholmod + umfpack".
  std::string backend_name() const;

 private:
  core::SparseSolver ldlt_;
  core::SparseSolver lu_;
  bool ldlt_analyzed_ = false, lu_analyzed_ = false;
  int lu_fallbacks_ = 0;
};

}  // namespace rsp::stages::rsp_detail
