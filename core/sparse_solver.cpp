#include "core/sparse_solver.h"

#include <Eigen/SparseCholesky>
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
  std::unique_ptr<Spd> spd;
  std::unique_ptr<General> general;
  bool analyzed = false;
  bool factorized = false;
};

SparseSolver::SparseSolver(SolverKind kind) : kind_(kind), impl_(std::make_unique<Impl>()) {
  if (kind == SolverKind::spd) {
    impl_->spd = std::make_unique<Impl::Spd>();
#ifdef RSP_HAVE_SUITESPARSE
    impl_->spd->cholmod().print = 0;  // failures are reported through Error, not CHOLMOD's stderr
#endif
  } else {
    impl_->general = std::make_unique<Impl::General>();
#ifdef RSP_HAVE_SUITESPARSE
    if (kind == SolverKind::symmetric_indefinite)
      impl_->general->umfpackControl()(UMFPACK_STRATEGY) = UMFPACK_STRATEGY_SYMMETRIC;
#endif
  }
}
SparseSolver::~SparseSolver() = default;
SparseSolver::SparseSolver(SparseSolver&&) noexcept = default;
SparseSolver& SparseSolver::operator=(SparseSolver&&) noexcept = default;

void SparseSolver::analyze(const SparseMatrix& a) {
  RSP_ASSERT(a.rows() == a.cols(), "sparse solver needs a square matrix, got " << a.rows() << "x" << a.cols());
  if (impl_->spd)
    impl_->spd->analyzePattern(a);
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
  Eigen::VectorXd x = impl_->spd ? Eigen::VectorXd(impl_->spd->solve(b)) : Eigen::VectorXd(impl_->general->solve(b));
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
