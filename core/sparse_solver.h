// The one sparse linear solver wrapper: stages never pick a factorization themselves.
//   spd:     symmetric positive definite (CHOLMOD supernodal when built with SuiteSparse,
//            Eigen::SimplicialLDLT otherwise)
//   general: square, possibly unsymmetric (UMFPACK when built with SuiteSparse, Eigen::SparseLU
//            otherwise)
//   symmetric_indefinite: symmetric matrices with indefinite or zero diagonal blocks, e.g. KKT
//            systems (UMFPACK with its symmetric strategy: AMD on A + A^T and diagonal pivots
//            preferred, which keeps the fill of saddle-point systems low; Eigen::SparseLU otherwise)
// analyze() does the symbolic analysis once for a sparsity pattern; factorize() can then be called
// repeatedly with new values on the same pattern (Newton iterations).
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace rsp::core {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

enum class SolverKind { spd, general, symmetric_indefinite };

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

}  // namespace rsp::core
