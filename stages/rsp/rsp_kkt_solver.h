// Linear solves of the rsp Newton-KKT system (RSP_MATH 5.3 "Factorization").
// Default path ("schur"): the positive definite primal Schur complement of the regularized KKT
// matrix (kkt_schur.h), factored by CHOLMOD supernodal LL^T, preconditions GMRES against the true
// KKT matrix to a relative residual of 1e-12 (kkt_gmres.h).
// Fallback and legacy path ("ldlt"): LDL^T of the quasi-definite regularization (-dc on the dual
// diagonal) with iterative refinement against the true KKT matrix; sparse LU (UMFPACK / SparseLU)
// when refinement does not reach the tolerance.
// Symbolic analysis once per pattern; numeric refactorization per Newton iteration.
// The environment variable RSP_KKT_METHOD (schur | schur_reuse | ldlt) overrides the default
// (benchmark comparisons).
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/sparse_solver.h"
#include "stages/rsp/kkt_schur.h"
#include "stages/rsp/rsp_kkt_problem.h"

namespace rsp::stages::rsp_detail {

// schur: fresh Schur factorization per solve; schur_reuse: GMRES with the previous factorization
// first (fresh one when it needs more than 20 iterations); ldlt: the legacy path.
enum class KktMethod { schur, schur_reuse, ldlt };

// Process-wide counters of all KKT solves (benchmark diagnostics only; not thread-safe).
struct KktSolverTotals {
  int solves = 0, factorizations = 0, reuses = 0, krylov_iterations = 0, ldlt_fallbacks = 0, lu_fallbacks = 0;
  double factor_seconds = 0, solve_seconds = 0;  // CPU time of this process
  // Phases of the Schur factorizations (CPU s): pattern build, S value refill, symbolic analysis,
  // numeric factorization (successful and failed attempts), and the failed attempts alone.
  double pattern_seconds = 0, refill_seconds = 0, analyze_seconds = 0, numeric_seconds = 0;
  int failed_factorizations = 0;
  double failed_seconds = 0;
  // Factorizations skipped because the matrix was bitwise the one of the held factorization (the
  // merit line search's second-order correction re-solves with its step's KKT matrix).
  int repeated_skipped = 0;
  double nnz_factor = 0, flops = 0;              // of the last analysis
};
KktSolverTotals& kkt_solver_totals();

class KktSolver {
 public:
  KktSolver();  // method from RSP_KKT_METHOD (default schur)
  explicit KktSolver(KktMethod method);
  // Solves k d = b, where k is the KKT matrix just assembled in `kkt` (kkt.assemble()).
  // `context` (iteration and residuals) goes into the error message when the solve fails.
  VectorXd solve(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, const std::string& context);
  // Inertia test and solve in one (RSP_MATH 5.3): the primal Schur complement S of k is positive
  // definite (Cholesky with a diagonal shift of at most 1e-10) iff H is positive definite on
  // ker [J; A], i.e. k has the inertia (n, m, 0) of a Newton step towards a local minimum.
  // Returns false (d undefined) when it is not. When S is positive definite but GMRES does not reach
  // the tolerance (k singular for another reason: dependent constraint rows, S9 at the zero start),
  // d comes from the LDL^T / LU path of solve(); the inertia test is then passed.
  bool solve_if_convex(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, VectorXd& d,
                       const std::string& context);
  // Inertia seen by the last solve() / solve_if_convex() (free: the Schur path's Cholesky is the
  // test): 1 = S factored with a shift <= 1e-10 (H positive definite on ker [J; A]), 0 = it did not
  // (indefinite, or only with a larger shift), -1 = not tested (LDL^T path without a Cholesky).
  int last_inertia() const;
  // Solves k d = b by the LDL^T / LU path directly (after solve_if_convex() failed: the Schur path
  // cannot factor this k, so retrying it would only cost failed Cholesky attempts).
  VectorXd solve_indefinite(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, const std::string& context);
  // Starts a new Newton solve with this solver (e.g. the restart attempt of solve_rsp): resets the
  // per-solve state (fallback counters, skip counters, the held numeric factorization) but keeps the
  // pattern maps and symbolic analyses, which are redone only when the KKT pattern differs.
  void begin_solve();
  int lu_fallbacks() const { return lu_fallbacks_; }
  int ldlt_fallbacks() const { return ldlt_fallbacks_; }
  // Backends used so far, e.g. "cholmod_schur_spd+gmres" or "cholmod_ldlt_nesdis + umfpack".
  std::string backend_name() const;
  KktMethod method() const { return method_; }
  // Lagged factorization: GMRES iterations allowed with the previous factorization before a fresh
  // one (0 = a fresh factorization per solve; schur_reuse: 20; env RSP_KKT_REUSE_BUDGET overrides).
  void set_reuse_budget(int iterations) { reuse_budget_ = iterations; }
  int reuse_budget() const { return reuse_budget_; }
  // dc factor of the second Schur attempt after Cholesky failed with the plain S (1e4; 0 = go to the
  // diagonal shifts directly, the solver of session 7; env RSP_KKT_RETRY_DC overrides).
  void set_retry_dc_scale(double scale) { retry_dc_scale_ = scale; }

 private:
  // schur_->factorize() with the phase times added to kkt_solver_totals(); rethrows its failure.
  void factor_schur(const core::SparseMatrix& k, double dc, double shift);
  VectorXd solve_ldlt(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, const std::string& context);
  bool solve_schur(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, VectorXd& d,
                   double max_shift = 1e-6, bool allow_reuse = true, bool* factored = nullptr);

  // Drops the pattern-dependent state when k's pattern differs from the one it was built for.
  void check_pattern(const core::SparseMatrix& k);

  // Values of the matrix behind a held factorization. A factorization is deterministic, so a solve
  // with bitwise the same matrix (and the same attempt sequence) skips it: the step is bitwise the
  // one a fresh factorization gives.
  struct HeldValues {
    std::vector<double> values;
    int state = 0;  // 0 none, 1 factored, 2 failed
    bool same(const core::SparseMatrix& a) const;
    void hold(const core::SparseMatrix& a, bool ok);
    void clear() { state = 0; }
  };
  HeldValues schur_held_, ldlt_held_, lu_held_;
  double schur_held_retry_dc_ = 0;  // retry_dc_scale_ of the held Schur attempt sequence

  KktMethod method_;
  unsigned long long pattern_hash_ = 0;  // of k's size, outer and inner indices (0 = none yet)
  std::unique_ptr<KktSchurSpd> schur_;
  core::SparseSolver ldlt_;
  core::SparseSolver lu_;
  bool schur_factored_ = false;
  bool ldlt_analyzed_ = false, lu_analyzed_ = false;
  int lu_fallbacks_ = 0, ldlt_fallbacks_ = 0;
  static constexpr double kUntested = -2.0;
  double factor_shift_ = -1.0;  // diagonal shift of the factorization held by schur_ (-1 none)
  int reuse_budget_ = 0;
  double retry_dc_scale_;
  double last_shift_ = kUntested;  // diagonal shift of the last Schur factorization (-1 failed, kUntested none)
  int schur_skip_ = 0;  // solves left that bypass the Schur path after a failure
  int convex_skip_gmres_ = 0;  // solve_if_convex() calls left that skip GMRES after it failed
};

}  // namespace rsp::stages::rsp_detail
