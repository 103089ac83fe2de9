// The one sparse linear solver wrapper: stages never pick a factorization themselves.
//   spd:     symmetric positive definite (CHOLMOD supernodal when built with SuiteSparse,
//            Eigen::SimplicialLDLT otherwise)
//   general: square, possibly unsymmetric (UMFPACK when built with SuiteSparse, Eigen::SparseLU
//            otherwise)
//   symmetric_indefinite: symmetric quasi-definite matrices, e.g. regularized KKT systems
//            [H + dx M, J^T; J, -dc I]: LDL^T without pivoting after a fill-reducing ordering
//            (CHOLMOD simplicial LDL^T with nested dissection; Eigen::SimplicialLDLT with AMD
//            otherwise). Much less fill than LU on saddle-point systems (factorization measured
//            30x faster than UMFPACK at 70k rows), but without pivoting it is only stable for
//            quasi-definite matrices: use solve_refined() against the unregularized matrix and check
//            its residual.
// analyze() does the symbolic analysis once for a sparsity pattern; factorize() can then be called
// repeatedly with new values on the same pattern (Newton iterations).
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <vector>

namespace rsp::core {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

enum class SolverKind { spd, general, symmetric_indefinite };

// Fill-reducing ordering of the CHOLMOD-based kinds (spd, symmetric_indefinite); ignored by the
// Eigen fallbacks and UMFPACK. automatic: the kind's default (spd: CHOLMOD's AMD-then-METIS
// choice; symmetric_indefinite: NESDIS). natural: no fill-reducing ordering (the caller has
// permuted the matrix already, e.g. with permutation() of an earlier, larger system).
enum class SparseOrdering { automatic, amd, metis, nesdis, natural };

// Statistics of the last symbolic analysis (CHOLMOD only; zero otherwise).
struct FactorStats {
  double nnz_factor = 0;  // nnz(L)
  double flops = 0;       // flop count of the numeric factorization
  bool supernodal = false;
};

class SparseSolver {
 public:
  explicit SparseSolver(SolverKind kind);
  ~SparseSolver();
  SparseSolver(SparseSolver&&) noexcept;
  SparseSolver& operator=(SparseSolver&&) noexcept;

  // Symbolic analysis of the pattern of a (compressed) matrix.
  void analyze(const SparseMatrix& a);
  // Numeric factorization; requires analyze() on the same pattern. Throws Error(stage_failed)
  // when the matrix is numerically singular (or not positive definite for spd).
  void factorize(const SparseMatrix& a);
  void compute(const SparseMatrix& a) {
    analyze(a);
    factorize(a);
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;
  // Iterative refinement of the solve against `a` (which may differ from the factorized matrix by
  // a small regularization): x += solve(b - a x) up to max_steps times or until
  // ||a x - b|| <= tolerance ||b||. Returns x; *relative_residual receives the final ||a x - b||/||b||.
  Eigen::VectorXd solve_refined(const SparseMatrix& a, const Eigen::VectorXd& b, int max_steps, double tolerance,
                                double* relative_residual = nullptr) const;

  // Call before analyze().
  void set_ordering(SparseOrdering ordering);
  FactorStats stats() const;
  // Pivot order of the last analyze(): entry k is the row of `a` eliminated k-th (the fill-reducing
  // ordering plus CHOLMOD's postorder). CHOLMOD kinds only; empty for the Eigen fallbacks and UMFPACK.
  std::vector<int> permutation() const;

  SolverKind kind() const { return kind_; }
  // "cholmod", "umfpack", "eigen_simplicial_ldlt" or "eigen_sparse_lu".
  std::string backend_name() const;

 private:
  struct Impl;
  SolverKind kind_;
  std::unique_ptr<Impl> impl_;
};

// True when the build links SuiteSparse (CHOLMOD/UMFPACK).
bool have_suitesparse();
// BLAS behind CHOLMOD's supernodal kernels: "openblas (<kernel>)" when the build links OpenBLAS,
// "system" otherwise (Debian's reference BLAS unless the libblas.so.3 alternative says otherwise).
std::string blas_backend();

}  // namespace rsp::core
