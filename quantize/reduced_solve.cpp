#include "quantize/reduced_solve.h"

#include <algorithm>
#include <ctime>
#include <string>
#include <cstdlib>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/log.h"

namespace rsp::quantize {

namespace {
constexpr double kMaxFillGrowth = 1.05;  // reused order: at most this much more fill than the last fresh one
// Process CPU time (the solves are single-threaded; wall time on the shared machines is load).
struct Clock {
  using time_point = std::clock_t;
  static time_point now() { return std::clock(); }
};
double since(Clock::time_point t) { return static_cast<double>(std::clock() - t) / CLOCKS_PER_SEC; }
// Ordering of a fresh analysis: RSP_QUANTIZE_SOLVE_ORDERING=automatic|amd|metis|nesdis (benchmark knob);
// default nested dissection when the order is reused (stanford-bunny 4k, 43 solves of one attempt, CPU:
// NESDIS 2.8M nnz(L), 0.4 s ordering, 4.2 s numeric factorization; AMD 3.9M, 0.05 s, 6.6 s), CHOLMOD's
// automatic choice (AMD here) when every solve orders afresh.
core::SparseOrdering fresh_ordering(bool reused) {
  const char* o = std::getenv("RSP_QUANTIZE_SOLVE_ORDERING");
  const std::string s = o ? o : "";
  if (s == "automatic") return core::SparseOrdering::automatic;
  return s == "amd" ? core::SparseOrdering::amd : s == "metis" ? core::SparseOrdering::metis
         : s == "nesdis" || reused ? core::SparseOrdering::nesdis : core::SparseOrdering::automatic;
}
}  // namespace

Eigen::VectorXd solve_reduced(const core::SparseMatrix& a, const Eigen::VectorXd& b, const core::SparseMatrix& t,
                              const Eigen::VectorXd& x0) {
  const core::SparseMatrix h = core::SparseMatrix(t.transpose()) * a * t;
  const Eigen::VectorXd rhs = t.transpose() * (b - a * x0);
  core::SparseSolver solver(core::SolverKind::spd);
  solver.compute(h);
  return solver.solve(rhs);
}

ReducedSolver::~ReducedSolver() {
  if (!std::getenv("RSP_QUANTIZE_SOLVE_LOG") || stats_.solves == 0) return;
  std::ostringstream os;
  os << "quantize: reduced solves (CPU): " << stats_.solves << " (" << stats_.fresh_orderings << " fresh orderings, "
     << stats_.reorderings << " after a fill check), nnz(L) "
     << stats_.nnz_factor_first << " -> " << stats_.nnz_factor_last << ", assemble " << stats_.seconds_assemble
     << " s, analyze " << stats_.seconds_analyze << " s, factor " << stats_.seconds_factor << " s, solve " << stats_.seconds_solve << " s";
  core::log_info(os.str());
}

Eigen::VectorXd ReducedSolver::solve(const core::SparseMatrix& a, const Eigen::VectorXd& b, const core::SparseMatrix& t,
                                     const Eigen::VectorXd& x0, const std::vector<int>& free_variables) {
  const int m = static_cast<int>(t.cols());
  RSP_ASSERT(static_cast<int>(free_variables.size()) == m,
             "reduced solve: " << free_variables.size() << " free variables for " << m << " columns");
  bool reuse = reuse_ && !rank_.empty() && m > 0 && fresh_nnz_ > 0;
  for (int j = 0; j < m && reuse; ++j) {
    const int v = free_variables[j];
    reuse = v >= 0 && v < static_cast<int>(rank_.size()) && rank_[v] >= 0;
  }
  ++stats_.solves;
  core::SparseSolver solver(core::SolverKind::spd);
  Eigen::VectorXd y;
  if (reuse) {
    // Columns of t in the stored pivot order: the k-th column of tp is column order[k] of t.
    std::vector<int> order(m);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int i, int j) { return rank_[free_variables[i]] < rank_[free_variables[j]]; });
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm(m);
    for (int k = 0; k < m; ++k) perm.indices()[order[k]] = k;  // column order[k] of t -> column k
    auto t0 = Clock::now();
    const core::SparseMatrix tp = t * perm.transpose();
    const core::SparseMatrix tpt = tp.transpose();
    const core::SparseMatrix h = tpt * a * tp;
    const Eigen::VectorXd rhs = tpt * (b - a * x0);
    stats_.seconds_assemble += since(t0);
    t0 = Clock::now();
    solver.set_ordering(core::SparseOrdering::natural);
    solver.analyze(h);
    stats_.seconds_analyze += since(t0);
    // The restricted order degrades once rounded translations merge the two sides of cuts (stanford-bunny
    // 4k: nnz(L) 3.9M -> 6.0M against 3.3M fresh): order afresh when it has more fill than the last fresh
    // ordering had (the systems only shrink, so that is an upper bound of a fresh ordering's fill).
    const double lnz = solver.stats().nnz_factor;
    reuse = !(lnz > kMaxFillGrowth * fresh_nnz_);
    if (reuse) {
      t0 = Clock::now();
      solver.factorize(h);
      stats_.seconds_factor += since(t0);
      t0 = Clock::now();
      const Eigen::VectorXd yp = solver.solve(rhs);
      stats_.seconds_solve += since(t0);
      y.resize(m);
      for (int k = 0; k < m; ++k) y[order[k]] = yp[k];
    } else {
      ++stats_.reorderings;
    }
  }
  if (!reuse) {
    solver = core::SparseSolver(core::SolverKind::spd);  // default ordering settings
    auto t0 = Clock::now();
    const core::SparseMatrix tt = t.transpose();
    const core::SparseMatrix h = tt * a * t;
    const Eigen::VectorXd rhs = tt * (b - a * x0);
    stats_.seconds_assemble += since(t0);
    t0 = Clock::now();
    solver.set_ordering(fresh_ordering(reuse_));
    solver.analyze(h);
    stats_.seconds_analyze += since(t0);
    t0 = Clock::now();
    solver.factorize(h);
    stats_.seconds_factor += since(t0);
    t0 = Clock::now();
    y = solver.solve(rhs);
    stats_.seconds_solve += since(t0);
    ++stats_.fresh_orderings;
    if (reuse_) {
      const std::vector<int> p = solver.permutation();
      if (static_cast<int>(p.size()) == m) {
        int nvar = 0;
        for (const int v : free_variables) nvar = std::max(nvar, v + 1);
        rank_.assign(std::max<int>(nvar, static_cast<int>(a.rows())), -1);
        for (int k = 0; k < m; ++k) rank_[free_variables[p[k]]] = k;
        fresh_nnz_ = solver.stats().nnz_factor;
      }
    }
  }
  const double nnz = solver.stats().nnz_factor;
  if (stats_.solves == 1) stats_.nnz_factor_first = nnz;
  stats_.nnz_factor_last = nnz;
  return y;
}

}  // namespace rsp::quantize
