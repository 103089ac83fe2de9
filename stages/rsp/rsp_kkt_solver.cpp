#include "stages/rsp/rsp_kkt_solver.h"

#include <limits>

#include "core/error.h"

namespace rsp::stages::rsp_detail {

using core::Error;
using core::ErrorCode;

namespace {
constexpr double kDualRegularization = 1e-10;  // -dc on the dual diagonal (RSP_MATH 5.2)
constexpr double kSolveTolerance = 1e-12;      // refinement target ||k d - b|| / ||b||
constexpr double kAcceptTolerance = 1e-9;      // worse than this: LU fallback
}  // namespace

KktSolver::KktSolver() : ldlt_(core::SolverKind::symmetric_indefinite), lu_(core::SolverKind::general) {}

VectorXd KktSolver::solve(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, const std::string& context) {
  VectorXd d;
  double rel = std::numeric_limits<double>::infinity();
  try {
    const core::SparseMatrix& kr = kkt.regularized(kDualRegularization);
    if (!ldlt_analyzed_) ldlt_.analyze(kr), ldlt_analyzed_ = true;
    ldlt_.factorize(kr);
    d = ldlt_.solve_refined(k, b, 10, kSolveTolerance, &rel);
  } catch (const Error&) {
    rel = std::numeric_limits<double>::infinity();  // zero pivot: fall back to LU below
  }
  if (!(rel <= kAcceptTolerance)) {
    try {
      if (!lu_analyzed_) lu_.analyze(k), lu_analyzed_ = true;
      lu_.factorize(k);
    } catch (const Error& e) {
      throw Error(ErrorCode::stage_failed, "rsp: KKT factorization failed at " + context + ": " + e.what());
    }
    d = lu_.solve_refined(k, b, 2, kSolveTolerance, &rel);
    ++lu_fallbacks_;
  }
  if (!d.allFinite()) throw Error(ErrorCode::stage_failed, "rsp: KKT solve produced non-finite values at " + context);
  return d;
}

std::string KktSolver::backend_name() const {
  return ldlt_.backend_name() + (lu_fallbacks_ > 0 ? " + " + lu_.backend_name() : "");
}

}  // namespace rsp::stages::rsp_detail
