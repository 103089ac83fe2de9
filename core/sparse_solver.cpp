#include "core/sparse_solver.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <Eigen/SparseLU>

#include "core/error.h"

#include <cstdlib>
#include <cstring>

#ifdef RSP_HAVE_OPENBLAS
extern "C" char* openblas_get_corename(void);
extern "C" void openblas_set_num_threads(int num_threads);
#endif

#ifdef RSP_HAVE_SUITESPARSE
#include <dlfcn.h>
// CHOLMOD's OpenMP regions run serially on the calling thread (issue 3). Debian's CHOLMOD 3.0 is
// built with OpenMP and opens a parallel region of CHOLMOD_OMP_NUM_THREADS (a compile-time 4, no
// run-time option) around the assembly loops of every supernode update; each region ends in a futex
// wake system call, also with OMP_THREAD_LIMIT=1. On the 2-core VM that cost most of the supernodal
// factorization: 50k-face rsp Schur complement (7 GFlop), 0.72 -> 0.32 s CPU per factorization
// (measured with the same matrix). This definition interposes libgomp's GOMP_parallel (GCC's entry
// of `#pragma omp parallel`; rsp itself uses no OpenMP): the outlined region runs once, where
// omp_get_num_threads() = 1 gives it every iteration of its static loop, as for an orphaned
// construct. The factor is bitwise the same (the loops write disjoint entries). The environment
// variable RSP_CHOLMOD_OPENMP=1 forwards to libgomp instead (benchmark comparisons).
extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags) {
  using Real = void (*)(void (*)(void*), void*, unsigned, unsigned);
  static const Real real = std::getenv("RSP_CHOLMOD_OPENMP") && std::strcmp(std::getenv("RSP_CHOLMOD_OPENMP"), "0") != 0
                               ? reinterpret_cast<Real>(dlsym(RTLD_NEXT, "GOMP_parallel"))
                               : nullptr;
  if (real) {
    real(fn, data, num_threads, flags);
    return;
  }
  fn(data);
}
#endif

#ifdef RSP_HAVE_SUITESPARSE
#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>
#endif

namespace rsp::core {

#ifdef RSP_HAVE_OPENBLAS
namespace {
// Once per process, before the first factorization.
void configure_openblas() {
  static const bool done = [] {
    if (!std::getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(1);
    return true;
  }();
  (void)done;
}
}  // namespace
#endif

struct SparseSolver::Impl {
#ifdef RSP_HAVE_SUITESPARSE
  // Eigen keeps the CHOLMOD factor protected; permutation() reads its pivot order.
  template <typename Base>
  struct WithFactor : Base {
    const cholmod_factor* factor() const { return this->m_cholmodFactor; }
  };
  using Spd = WithFactor<Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>>;
  using General = Eigen::UmfPackLU<SparseMatrix>;
#else
  using Spd = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower>;
  using General = Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>>;
#endif
#ifdef RSP_HAVE_SUITESPARSE
  using Ldlt = WithFactor<Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower>>;
#else
  using Ldlt = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>;
#endif
  std::unique_ptr<Spd> spd;
  std::unique_ptr<General> general;
  std::unique_ptr<Ldlt> ldlt;
  bool analyzed = false;
  bool factorized = false;
  bool empty = false;  // 0 x 0 system
};

SparseSolver::SparseSolver(SolverKind kind) : kind_(kind), impl_(std::make_unique<Impl>()) {
#ifdef RSP_HAVE_OPENBLAS
  // One BLAS thread unless OPENBLAS_NUM_THREADS says otherwise: on the shared 2-core machines
  // OpenBLAS's spinning worker threads cost 2.5x CPU time in the supernodal factorization (50k-face
  // rsp solve: 19.7 s against 7.7 s CPU, measured under load).
  configure_openblas();
#endif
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
#ifdef RSP_HAVE_SUITESPARSE
namespace {
void apply_ordering(cholmod_common& c, SparseOrdering o) {
  if (o == SparseOrdering::automatic) return;
  c.nmethods = 1;
  c.method[0].ordering = o == SparseOrdering::amd     ? CHOLMOD_AMD
                         : o == SparseOrdering::metis ? CHOLMOD_METIS
                         : o == SparseOrdering::natural ? CHOLMOD_NATURAL
                                                        : CHOLMOD_NESDIS;
}
}  // namespace
#endif

void SparseSolver::set_ordering(SparseOrdering ordering) {
#ifdef RSP_HAVE_SUITESPARSE
  if (impl_->spd) apply_ordering(impl_->spd->cholmod(), ordering);
  if (impl_->ldlt) apply_ordering(impl_->ldlt->cholmod(), ordering == SparseOrdering::automatic ? SparseOrdering::nesdis : ordering);
#else
  (void)ordering;
#endif
}

FactorStats SparseSolver::stats() const {
  FactorStats st;
#ifdef RSP_HAVE_SUITESPARSE
  Impl& m = *impl_;  // Eigen's cholmod() accessor is non-const
  const cholmod_common* c = m.spd ? &m.spd->cholmod() : m.ldlt ? &m.ldlt->cholmod() : nullptr;
  if (c && impl_->analyzed) {
    st.nnz_factor = c->lnz;
    st.flops = c->fl;
    st.supernodal = impl_->spd != nullptr;
  }
#endif
  return st;
}

std::vector<int> SparseSolver::permutation() const {
  std::vector<int> perm;
#ifdef RSP_HAVE_SUITESPARSE
  const cholmod_factor* f = !impl_->analyzed || impl_->empty ? nullptr
                            : impl_->spd                     ? impl_->spd->factor()
                            : impl_->ldlt                    ? impl_->ldlt->factor()
                                                             : nullptr;
  if (f && f->Perm) {
    const int* p = static_cast<const int*>(f->Perm);
    perm.assign(p, p + f->n);
  }
#endif
  return perm;
}

SparseSolver::~SparseSolver() = default;
SparseSolver::SparseSolver(SparseSolver&&) noexcept = default;
SparseSolver& SparseSolver::operator=(SparseSolver&&) noexcept = default;

void SparseSolver::analyze(const SparseMatrix& a) {
  RSP_ASSERT(a.rows() == a.cols(), "sparse solver needs a square matrix, got " << a.rows() << "x" << a.cols());
  impl_->empty = a.rows() == 0;  // every unknown fixed (e.g. all-feature parts): CHOLMOD crashes on 0 x 0
  if (impl_->empty) {
  } else if (impl_->spd)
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
  RSP_ASSERT((a.rows() == 0) == impl_->empty, "factorize(): size differs from the analyzed pattern");
  Eigen::ComputationInfo info = Eigen::Success;
  if (impl_->empty) {
  } else if (impl_->spd) {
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
  if (impl_->empty) return Eigen::VectorXd::Zero(b.rows());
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

std::string blas_backend() {
#ifdef RSP_HAVE_OPENBLAS
  // Referencing an OpenBLAS symbol also keeps the library a direct dependency under --as-needed.
  return std::string("openblas (") + openblas_get_corename() + ")";
#else
  return "system";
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
