#include "stages/rsp/rsp_kkt_solver.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>

#include "core/error.h"
#include "stages/rsp/kkt_gmres.h"

namespace rsp::stages::rsp_detail {

using core::Error;
using core::ErrorCode;

namespace {
constexpr double kDualRegularization = 1e-10;  // -dc on the dual diagonal (RSP_MATH 5.2)
constexpr double kSolveTolerance = 1e-12;      // refinement target ||k d - b|| / ||b||
constexpr double kAcceptTolerance = 1e-9;      // worse than this: LU fallback
// Schur path: dc = tau * mean ||B_r||^2 / max H_ii, so the refinement contraction of k_reg^{-1} k is
// about tau on well-separated constraint directions while cond(S) stays near 1e10 (measured).
constexpr double kSchurTau = 1e-8;
constexpr int kKrylovMaxIterations = 60;
constexpr KktMethod kDefaultMethod = KktMethod::schur;
constexpr int kReuseMaxIterations = 20;
constexpr double kSchurRetryDcScale = 1e4;  // second attempt of a failed Schur factorization (solve_schur)
constexpr int kSchurSkipAfterFailure = 4;  // GMRES budget with an older factorization

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

KktMethod method_from_env() {
  const char* s = std::getenv("RSP_KKT_METHOD");
  const std::string m = s ? s : "";
  if (m == "ldlt") return KktMethod::ldlt;
  if (m == "schur_reuse") return KktMethod::schur_reuse;
  if (m == "schur") return KktMethod::schur;
  return kDefaultMethod;
}

// dc of the Schur path from the scales of H (primal diagonal) and B (dual columns) in k.
double schur_regularization(const core::SparseMatrix& k, int n) {
  const int* outer = k.outerIndexPtr();
  const int* inner = k.innerIndexPtr();
  const double* val = k.valuePtr();
  double h_max = 0, b2 = 0;
  for (int c = 0; c < n; ++c)
    for (int q = outer[c]; q < outer[c + 1]; ++q)
      if (inner[q] == c) h_max = std::max(h_max, std::abs(val[q]));
  const int m = static_cast<int>(k.cols()) - n;
  for (int c = n; c < k.cols(); ++c)
    for (int q = outer[c]; q < outer[c + 1] && inner[q] < n; ++q) b2 += val[q] * val[q];
  if (m == 0 || h_max == 0 || b2 == 0) return 1.0;
  // env RSP_KKT_TAU overrides kSchurTau (benchmark comparisons; 1e-4 makes lagged factorizations
  // better preconditioners but the inertia test less sharp, see set_reuse_budget()).
  static const double tau = std::getenv("RSP_KKT_TAU") ? std::atof(std::getenv("RSP_KKT_TAU")) : kSchurTau;
  return tau * (b2 / m) / h_max;
}
}  // namespace

KktSolverTotals& kkt_solver_totals() {
  static KktSolverTotals totals;
  return totals;
}

KktSolver::KktSolver() : KktSolver(method_from_env()) {}

KktSolver::KktSolver(KktMethod method)
    : method_(method), ldlt_(core::SolverKind::symmetric_indefinite), lu_(core::SolverKind::general),
      retry_dc_scale_(kSchurRetryDcScale) {
  if (method_ == KktMethod::schur_reuse) reuse_budget_ = kReuseMaxIterations;
  if (const char* e = std::getenv("RSP_KKT_RETRY_DC")) retry_dc_scale_ = std::atof(e);
  if (const char* e = std::getenv("RSP_KKT_REUSE_BUDGET"); e && method_ != KktMethod::ldlt)
    reuse_budget_ = std::max(0, std::atoi(e));
}

bool KktSolver::HeldValues::same(const core::SparseMatrix& a) const {
  const size_t nnz = static_cast<size_t>(a.nonZeros());
  return state != 0 && values.size() == nnz && std::memcmp(values.data(), a.valuePtr(), nnz * sizeof(double)) == 0;
}

void KktSolver::HeldValues::hold(const core::SparseMatrix& a, bool ok) {
  values.assign(a.valuePtr(), a.valuePtr() + a.nonZeros());
  state = ok ? 1 : 2;
}

void KktSolver::begin_solve() {
  schur_held_.clear();
  ldlt_held_.clear();
  lu_held_.clear();
  schur_factored_ = false;
  factor_shift_ = -1.0;
  last_shift_ = kUntested;
  lu_fallbacks_ = ldlt_fallbacks_ = 0;
  schur_skip_ = convex_skip_gmres_ = 0;
}

void KktSolver::check_pattern(const core::SparseMatrix& k) {
  unsigned long long h = 1469598103934665603ull;  // FNV-1a
  auto mix = [&h](long long v) { h = (h ^ static_cast<unsigned long long>(v)) * 1099511628211ull; };
  mix(k.rows());
  mix(k.cols());
  for (int c = 0; c <= k.cols(); ++c) mix(k.outerIndexPtr()[c]);
  for (int q = 0; q < k.outerIndexPtr()[k.cols()]; ++q) mix(k.innerIndexPtr()[q]);
  if (h == 0) h = 1;
  if (h == pattern_hash_) return;
  if (pattern_hash_ != 0) {  // a new pattern: new Schur pattern map and symbolic analyses
    schur_held_.clear();
    ldlt_held_.clear();
    lu_held_.clear();
    schur_.reset();
    schur_factored_ = false;
    factor_shift_ = -1.0;
    ldlt_ = core::SparseSolver(core::SolverKind::symmetric_indefinite);
    lu_ = core::SparseSolver(core::SolverKind::general);
    ldlt_analyzed_ = lu_analyzed_ = false;
  }
  pattern_hash_ = h;
}

bool KktSolver::solve_if_convex(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, VectorXd& d,
                                const std::string& context) {
  check_pattern(k);
  KktSolverTotals& tot = kkt_solver_totals();
  ++tot.solves;
  bool factored = false;
  if (convex_skip_gmres_ > 0 && schur_) {
    // GMRES failed on the last convex solves (k near singular, S positive definite): the Cholesky
    // factorization alone is the inertia test, the step comes from LDL^T / LU directly.
    --convex_skip_gmres_;
    const double t0 = cpu_seconds();
    schur_held_.clear();  // not solve_schur()'s attempt sequence
    last_shift_ = factor_shift_ = -1.0;
    for (double shift : {0.0, 1e-10}) {  // shift 0 first, as in solve_schur()
      try {
        factor_schur(k, schur_regularization(k, kkt.num_variables()), shift);
        factored = true;
        last_shift_ = factor_shift_ = shift;
        break;
      } catch (const Error&) {
      }
    }
    tot.factor_seconds += cpu_seconds() - t0;
    schur_factored_ = factored;
    if (!factored) return false;
    ++tot.factorizations;
  } else {
    if (solve_schur(kkt, k, b, d, 1e-10, true, &factored)) return true;
    if (!factored) return false;  // S indefinite: H not positive definite on ker B
    convex_skip_gmres_ = kSchurSkipAfterFailure;
  }
  schur_skip_ = std::max(schur_skip_, convex_skip_gmres_);  // solve() goes to LDL^T too meanwhile
  ++ldlt_fallbacks_;
  ++kkt_solver_totals().ldlt_fallbacks;
  d = solve_ldlt(kkt, k, b, context);
  return true;
}

bool KktSolver::solve_schur(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, VectorXd& d,
                            double max_shift, bool allow_reuse, bool* factored) {
  if (factored) *factored = false;
  KktSolverTotals& tot = kkt_solver_totals();
  const int n = kkt.num_variables();
  const bool trace = std::getenv("RSP_KKT_TRACE") != nullptr;
  auto precondition = [&](const VectorXd& v) { return schur_->apply(v); };
  // Lagged factorization (RSP_MATH 5.3 "reuse"): the factorization of an earlier KKT matrix
  // preconditions GMRES on the new one to the same tolerance; a fresh factorization only when that
  // does not converge within reuse_budget_ iterations. Off by default (budget 0): measured on the
  // 50k spherified cube, a lagged solve needs 11-13 GMRES iterations (0.55-0.7 s CPU, a preconditioner
  // application is ~1/13 of a factorization), as much as a factorization and its 2 iterations; with
  // RSP_KKT_TAU=1e-4 it needs 7-12 (2 factorizations instead of 9, about -20% CPU at 50k, but slower
  // on the 10-20k MAMBO census meshes, and a less sharp inertia test). The
  // unconverged iterate is the warm start of the fresh solve. A reused step inherits the inertia of
  // the factorization it reuses, which must have passed the test (shift <= 1e-10) when the caller
  // asks for it (max_shift <= 1e-10, solve_if_convex()); a k that lost it makes GMRES with the
  // positive definite preconditioner slow, so the budget runs out and the fresh Cholesky tests it.
  const bool inertia_wanted = max_shift <= 1e-10;
  const bool factor_convex = factor_shift_ >= 0.0 && factor_shift_ <= 1e-10;
  const int reuse_its = allow_reuse ? reuse_budget_ : 0;
  VectorXd warm;
  double warm_rel = std::numeric_limits<double>::infinity();
  if (schur_ && schur_factored_ && reuse_its > 0 && (!inertia_wanted || factor_convex)) {
    const double t1 = cpu_seconds();
    d = schur_->apply(b);
    const GmresResult r = gmres_solve(k, precondition, b, d, kSolveTolerance, reuse_its);
    tot.solve_seconds += cpu_seconds() - t1;
    tot.krylov_iterations += r.iterations;
    if (trace) std::fprintf(stderr, "kkt schur reuse: gmres its %d rel %.2e\n", r.iterations, r.relative_residual);
    if (r.converged && d.allFinite()) {
      ++tot.reuses;
      last_shift_ = factor_shift_;  // inherited from the reused factorization
      return true;
    }
    if (d.allFinite()) warm = d, warm_rel = r.relative_residual;
  }
  if (!schur_) {
    const char* o = std::getenv("RSP_KKT_ORDERING");
    const std::string os = o ? o : "";
    schur_ = std::make_unique<KktSchurSpd>(n, os == "amd"      ? core::SparseOrdering::amd
                                              : os == "metis"  ? core::SparseOrdering::metis
                                              : os == "automatic" ? core::SparseOrdering::automatic
                                                               : core::SparseOrdering::nesdis);
  }
  // Plain S first; when Cholesky meets a non-positive pivot, retry with a larger dc, then with a
  // growing relative diagonal shift (S numerically semi-definite, see kkt_schur.h). A truly
  // indefinite S fails all of them. The larger dc: at the zero start on meshes without fixed faces
  // the global theta rotation is held only by the 1e-8 proximal term, below the rounding of
  // S ~ B^T B / dc at 100k triangles (spherified cube n = 91: shift 0 fails). S(c dc) = S(dc) -
  // (1 - 1/c) B^T B / dc is a stronger test than S(dc) (S(c dc) positive definite => S(dc) too),
  // so its shift 0 passes the inertia test honestly; it preconditions GMRES in 2 iterations (dc x
  // 1e3 .. 1e4: 2, 1e5: 3, 1e2: Cholesky fails too) where the shift 1e-10 took 57 (5.5 s CPU).
  // The held factorization came from this attempt sequence on bitwise the same k, and its shift is
  // within max_shift (the attempts are tried in a fixed order, so the sequence would stop at it
  // again): the factorization is skipped, the solve below is the same.
  const bool repeated = schur_factored_ && schur_held_.state == 1 && schur_held_retry_dc_ == retry_dc_scale_ &&
                        factor_shift_ >= 0.0 && factor_shift_ <= max_shift && schur_held_.same(k);
  if (repeated) {
    ++tot.repeated_skipped;
    last_shift_ = factor_shift_;
  } else {
    schur_factored_ = false;
    schur_held_.clear();
    const double dc = schur_regularization(k, n);
    const double t0 = cpu_seconds();
    // The inertia test (max_shift 1e-10) also starts at shift 0: a shifted S preconditions GMRES much
    // worse (M6: 27 GMRES iterations per solve instead of 1, 2.4x the solve's CPU), and a plain S that
    // factors is the same answer to the test as a shifted one.
    last_shift_ = -1.0;
    factor_shift_ = -1.0;
    struct Attempt {
      double dc_scale, shift;
    };
    for (const Attempt a : {Attempt{1, 0.0}, Attempt{retry_dc_scale_, 0.0}, Attempt{1, 1e-10}, Attempt{1, 1e-8}, Attempt{1, 1e-6}}) {
      if (a.shift > max_shift) break;
      if (!(a.dc_scale > 0)) continue;
      try {
        factor_schur(k, a.dc_scale * dc, a.shift);
        schur_factored_ = true;
        last_shift_ = factor_shift_ = a.shift;
        if (trace && (a.shift > 0 || a.dc_scale != 1))
          std::fprintf(stderr, "kkt schur: diagonal shift %.0e, dc x %.0e\n", a.shift, a.dc_scale);
        break;
      } catch (const Error&) {
      }
    }
    tot.factor_seconds += cpu_seconds() - t0;
    if (!schur_factored_) return false;  // S not positive definite: LDL^T / LU below
    schur_held_.hold(k, true);
    schur_held_retry_dc_ = retry_dc_scale_;
    ++tot.factorizations;
    tot.nnz_factor = schur_->stats().nnz_factor;
    tot.flops = schur_->stats().flops;
  }
  if (factored) *factored = true;
  const double t1 = cpu_seconds();
  d = schur_->apply(b);
  if (warm.size() == d.size() && warm_rel < (b - k * d).norm() / std::max(b.norm(), 1e-300)) d = warm;
  const GmresResult r = gmres_solve(k, precondition, b, d, kSolveTolerance, kKrylovMaxIterations);
  tot.solve_seconds += cpu_seconds() - t1;
  tot.krylov_iterations += r.iterations;
  if (trace)
    std::fprintf(stderr, "kkt schur: dc %.3e gmres its %d rel %.2e  lnz %.3g fl %.3g  factor total %.3fs solve total %.3fs\n",
                 schur_->dc(), r.iterations, r.relative_residual, tot.nnz_factor, tot.flops, tot.factor_seconds,
                 tot.solve_seconds);
  return r.converged && d.allFinite();
}

void KktSolver::factor_schur(const core::SparseMatrix& k, double dc, double shift) {
  KktSolverTotals& tot = kkt_solver_totals();
  auto add = [&](bool failed) {
    const KktSchurSpd::PhaseTimes& t = schur_->last_times();
    tot.pattern_seconds += t.pattern;
    tot.refill_seconds += t.refill;
    tot.analyze_seconds += t.analyze;
    tot.numeric_seconds += t.numeric;
    if (failed) ++tot.failed_factorizations, tot.failed_seconds += t.numeric;
  };
  try {
    schur_->factorize(k, dc, shift);
  } catch (...) {
    add(true);
    throw;
  }
  add(false);
}

VectorXd KktSolver::solve(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, const std::string& context) {
  check_pattern(k);
  ++kkt_solver_totals().solves;
  if (method_ != KktMethod::ldlt) {
    // After a failed Schur solve (S indefinite: H not positive definite on ker B, e.g. negative
    // cotan weights) the next kSchurSkipAfterFailure solves go straight to LDL^T: the failed
    // Cholesky attempts (4 shifts) would otherwise cost 4 factorizations per Newton step.
    if (schur_skip_ > 0) {
      --schur_skip_;
      last_shift_ = kUntested;
    } else {
      VectorXd d;
      if (solve_schur(kkt, k, b, d)) return d;
      schur_skip_ = kSchurSkipAfterFailure;
    }
    ++ldlt_fallbacks_;
    ++kkt_solver_totals().ldlt_fallbacks;
  } else {
    last_shift_ = kUntested;
  }
  return solve_ldlt(kkt, k, b, context);
}

VectorXd KktSolver::solve_indefinite(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b,
                                     const std::string& context) {
  check_pattern(k);
  ++kkt_solver_totals().solves;
  ++ldlt_fallbacks_;
  ++kkt_solver_totals().ldlt_fallbacks;
  return solve_ldlt(kkt, k, b, context);
}

int KktSolver::last_inertia() const {
  if (last_shift_ == kUntested) return -1;
  return last_shift_ >= 0.0 && last_shift_ <= 1e-10 ? 1 : 0;
}

VectorXd KktSolver::solve_ldlt(KktProblem& kkt, const core::SparseMatrix& k, const VectorXd& b, const std::string& context) {
  KktSolverTotals& tot = kkt_solver_totals();
  VectorXd d;
  double rel = std::numeric_limits<double>::infinity();
  try {
    const double t0 = cpu_seconds();
    const core::SparseMatrix& kr = kkt.regularized(kDualRegularization);
    if (!ldlt_analyzed_) ldlt_.analyze(kr), ldlt_analyzed_ = true;
    if (ldlt_held_.same(kr)) {  // bitwise the matrix of the held factorization (see HeldValues)
      ++tot.repeated_skipped;
      if (ldlt_held_.state == 2) throw Error(ErrorCode::stage_failed, "LDL^T: zero pivot (repeated matrix)");
    } else {
      ldlt_held_.clear();
      try {
        ldlt_.factorize(kr);
      } catch (const Error&) {
        ldlt_held_.hold(kr, false);
        throw;
      }
      ldlt_held_.hold(kr, true);
      ++tot.factorizations;
    }
    const double t1 = cpu_seconds();
    tot.factor_seconds += t1 - t0;
    if (method_ == KktMethod::ldlt) tot.nnz_factor = ldlt_.stats().nnz_factor, tot.flops = ldlt_.stats().flops;
    d = ldlt_.solve_refined(k, b, 10, kSolveTolerance, &rel);
    if (std::getenv("RSP_KKT_TRACE"))
      std::fprintf(stderr, "kkt ldlt: rel %.2e  lnz %.3g fl %.3g  factor total %.3fs\n", rel, ldlt_.stats().nnz_factor,
                   ldlt_.stats().flops, tot.factor_seconds);
    tot.solve_seconds += cpu_seconds() - t1;
  } catch (const Error&) {
    rel = std::numeric_limits<double>::infinity();  // zero pivot: fall back to LU below
  }
  if (!(rel <= kAcceptTolerance)) {
    try {
      if (!lu_analyzed_) lu_.analyze(k), lu_analyzed_ = true;
      if (lu_held_.same(k)) {  // bitwise the matrix of the held factorization (see HeldValues)
        ++tot.repeated_skipped;
        if (lu_held_.state == 2) throw Error(ErrorCode::stage_failed, "LU: numerically singular (repeated matrix)");
      } else {
        lu_held_.clear();
        try {
          lu_.factorize(k);
        } catch (const Error&) {
          lu_held_.hold(k, false);
          throw;
        }
        lu_held_.hold(k, true);
      }
    } catch (const Error& e) {
      throw Error(ErrorCode::stage_failed, "rsp: KKT factorization failed at " + context + ": " + e.what());
    }
    d = lu_.solve_refined(k, b, 2, kSolveTolerance, &rel);
    ++lu_fallbacks_;
    ++tot.lu_fallbacks;
  }
  if (!d.allFinite()) throw Error(ErrorCode::stage_failed, "rsp: KKT solve produced non-finite values at " + context);
  return d;
}

std::string KktSolver::backend_name() const {
  std::string name = method_ != KktMethod::ldlt ? "cholmod_schur_spd+gmres" : ldlt_.backend_name();
  if (method_ != KktMethod::ldlt && ldlt_fallbacks_ > 0) name += " + " + ldlt_.backend_name();
  if (lu_fallbacks_ > 0) name += " + " + lu_.backend_name();
  return name;
}

}  // namespace rsp::stages::rsp_detail
