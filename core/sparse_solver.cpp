#include "core/sparse_solver.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <Eigen/SparseLU>

#include "core/error.h"

#ifdef RSP_HAVE_SUITESPARSE
#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>
#endif

namespace rsp::core {

struct SparseSolver::Impl {
#ifdef RSP_HAVE_SUITESPARSE
  using Spd = Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>;
  using General = Eigen::UmfPackLU<SparseMatrix>;
#else
  using Spd = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower>;
  using General = Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>>;
#endif
#ifdef RSP_HAVE_SUITESPARSE
  using Ldlt = Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower>;
#else
  using Ldlt = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>;
#endif
  std::unique_ptr<Spd> spd;
  std::unique_ptr<General> general;
  std::unique_ptr<Ldlt> ldlt;
  bool analyzed = false;
  bool factorized = false;
};

SparseSolver::SparseSolver(SolverKind kind) : kind_(kind), impl_(std::make_unique<Impl>()) {
  if (kind == SolverKind::spd) {
    impl_->spd = std::make_unique<Impl::Spd>();
#ifdef RSP_HAVE_SUITESPARSE
    impl_->spd->cholmod().print = 0;  // failures are reported through Error, not CHOLMOD's stderr
#endif
  } else if (kind == SolverKind::symmetric_indefinite) {
    impl_->ldlt = std::make_unique<Impl::Ldlt>();
#ifdef RSP_HAVE_SUITESPARSE
    // Simplicial LDL^T (no pivoting) with CHOLMOD's nested dissection ordering: on a 70k-row KKT
    // system 30% less fill and 2.5x faster factorization than AMD (measured).
    impl_->ldlt->setMode(Eigen::CholmodLDLt);
    impl_->ldlt->cholmod().nmethods = 1;
    impl_->ldlt->cholmod().method[0].ordering = CHOLMOD_NESDIS;
    impl_->ldlt->cholmod().print = 0;
#endif
  } else {
    impl_->general = std::make_unique<Impl::General>();
  }
}
SparseSolver::~SparseSolver() = default;
SparseSolver::SparseSolver(SparseSolver&&) noexcept = default;
SparseSolver& SparseSolver::operator=(SparseSolver&&) noexcept = default;

void SparseSolver::analyze(const SparseMatrix& a) {
  RSP_ASSERT(a.rows() == a.cols(), "sparse solver needs a square matrix, got " << a.rows() << "x" << a.cols());
  if (impl_->spd)
    impl_->spd->analyzePattern(a);
  else if (impl_->ldlt)
    impl_->ldlt->analyzePattern(a);
  else
    impl_->general->analyzePattern(a);
  impl_->analyzed = true;
  impl_->factorized = false;
}

void SparseSolver::factorize(const SparseMatrix& a) {
  RSP_ASSERT(impl_->analyzed, "factorize() before analyze()");
  Eigen::ComputationInfo info;
  if (impl_->spd) {
    impl_->spd->factorize(a);
    info = impl_->spd->info();
  } else if (impl_->ldlt) {
    impl_->ldlt->factorize(a);
    info = impl_->ldlt->info();
  } else {
    impl_->general->factorize(a);
    info = impl_->general->info();
  }
  impl_->factorized = info == Eigen::Success;
  if (!impl_->factorized)
    throw Error(ErrorCode::stage_failed,
                std::string("sparse factorization (") + backend_name() + ") failed: matrix of size " +
                    std::to_string(a.rows()) + " is numerically singular" +
                    (kind_ == SolverKind::spd ? " or not positive definite" : ""));
}

Eigen::VectorXd SparseSolver::solve(const Eigen::VectorXd& b) const {
  RSP_ASSERT(impl_->factorized, "solve() without a successful factorization");
  if (impl_->spd) return impl_->spd->solve(b);
  if (impl_->ldlt) return impl_->ldlt->solve(b);
  return impl_->general->solve(b);
}

Eigen::VectorXd SparseSolver::solve_refined(const SparseMatrix& a, const Eigen::VectorXd& b, int max_steps,
                                            double tolerance, double* relative_residual) const {
  Eigen::VectorXd x = solve(b);
  const double bnorm = std::max(b.norm(), 1e-300);
  double rel = (a * x - b).norm() / bnorm;
  for (int step = 0; step < max_steps && rel > tolerance; ++step) {
    const Eigen::VectorXd r = b - a * x;
    const Eigen::VectorXd x_new = x + solve(r);
    const double rel_new = (a * x_new - b).norm() / bnorm;
    if (!(rel_new < rel)) break;  // refinement stopped helping
    x = x_new;
    rel = rel_new;
  }
  if (relative_residual) *relative_residual = rel;
  return x;
}


Eigen::MatrixXd SparseSolver::solve(const Eigen::MatrixXd& b) const {
  RSP_ASSERT(impl_->factorized, "solve() without a successful factorization");
  Eigen::MatrixXd x(b.rows(), b.cols());
  for (int j = 0; j < b.cols(); ++j) x.col(j) = solve(Eigen::VectorXd(b.col(j)));
  return x;
}

std::string SparseSolver::backend_name() const {
  #ifdef RSP_HAVE_SUITESPARSE
  if (kind_ == SolverKind::symmetric_indefinite) return "cholmod_ldlt_nesdis";
#else
  if (kind_ == SolverKind::symmetric_indefinite) return "eigen_simplicial_ldlt_amd";
#endif
#ifdef RSP_HAVE_SUITESPARSE
  return kind_ == SolverKind::spd ? "cholmod" : "umfpack";
#else
  return kind_ == SolverKind::spd ? "eigen_simplicial_ldlt" : "eigen_sparse_lu";
#endif
}

bool have_suitesparse() {
#ifdef RSP_HAVE_SUITESPARSE
  return true;
#else
  return false;
#endif
}

}  // namespace rsp::core
