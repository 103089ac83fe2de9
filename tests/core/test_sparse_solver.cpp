// The sparse solver wrapper: SPD and general solves against known solutions, singular detection,
// refactorization on a fixed pattern.
#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"
#include "core/sparse_solver.h"

using namespace rsp::core;

namespace {

// 1D Dirichlet Laplacian plus shift: SPD tridiagonal.
SparseMatrix laplacian_1d(int n, double shift) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 + shift);
    if (i > 0) t.emplace_back(i, i - 1, -1.0);
    if (i + 1 < n) t.emplace_back(i, i + 1, -1.0);
  }
  SparseMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  return a;
}

}  // namespace

TEST(SparseSolver, SpdSolveAndRefactorize) {
  const int n = 200;
  SparseSolver solver(SolverKind::spd);
  SparseMatrix a = laplacian_1d(n, 0.0);
  solver.analyze(a);
  for (double shift : {0.0, 0.5, 3.0}) {
    a = laplacian_1d(n, shift);
    solver.factorize(a);
    Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
    Eigen::VectorXd x = solver.solve(Eigen::VectorXd(a * x_true));
    EXPECT_LT((x - x_true).norm() / x_true.norm(), 1e-10) << "shift " << shift;
  }
}

TEST(SparseSolver, GeneralSolvesIndefiniteKkt) {
  // [[L, B^T], [B, 0]] with one constraint row: symmetric indefinite.
  const int n = 50;
  SparseMatrix l = laplacian_1d(n, 0.1);
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < l.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(l, k); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  for (int i = 0; i < n; ++i) {
    t.emplace_back(n, i, 1.0);
    t.emplace_back(i, n, 1.0);
  }
  SparseMatrix kkt(n + 1, n + 1);
  kkt.setFromTriplets(t.begin(), t.end());
  kkt.makeCompressed();
  SparseSolver solver(SolverKind::general);
  solver.compute(kkt);
  Eigen::VectorXd x_true = Eigen::VectorXd::Random(n + 1);
  Eigen::VectorXd x = solver.solve(Eigen::VectorXd(kkt * x_true));
  EXPECT_LT((x - x_true).norm() / x_true.norm(), 1e-10);
  EXPECT_EQ(solver.backend_name(), have_suitesparse() ? "umfpack" : "eigen_sparse_lu");
}

TEST(SparseSolver, SingularMatrixIsAStageError) {
  SparseMatrix a(3, 3);
  a.insert(0, 0) = 1.0;
  a.insert(1, 1) = 1.0;  // row/column 2 empty: singular
  a.makeCompressed();
  for (SolverKind kind : {SolverKind::spd, SolverKind::general}) {
    SparseSolver solver(kind);
    solver.analyze(a);
    try {
      solver.factorize(a);
      FAIL() << "expected a singular-matrix error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::stage_failed);
      EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos);
    }
  }
}

TEST(SparseSolver, QuasiDefiniteLdltWithRefinementSolvesTheUnregularizedKkt) {
  // [[L, B^T], [B, 0]] with 3 constraint rows; the factorized copy has -1e-10 on the dual diagonal.
  const int n = 300, m = 3;
  SparseMatrix l = laplacian_1d(n, 0.05);
  std::vector<Eigen::Triplet<double>> t, tr;
  for (int k = 0; k < l.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(l, k); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  for (int r = 0; r < m; ++r)
    for (int i = r; i < n; i += 7) {
      t.emplace_back(n + r, i, 1.0 + r);
      t.emplace_back(i, n + r, 1.0 + r);
    }
  tr = t;
  for (int r = 0; r < m; ++r) tr.emplace_back(n + r, n + r, -1e-10);
  SparseMatrix kkt(n + m, n + m), reg(n + m, n + m);
  kkt.setFromTriplets(t.begin(), t.end());
  reg.setFromTriplets(tr.begin(), tr.end());
  SparseSolver solver(SolverKind::symmetric_indefinite);
  solver.compute(reg);
  Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(n + m, 1.0, -2.0);
  const Eigen::VectorXd b = kkt * x_true;
  const double plain = (kkt * solver.solve(b) - b).norm() / b.norm();
  double refined = 1.0;
  Eigen::VectorXd x = solver.solve_refined(kkt, b, 10, 1e-14, &refined);
  EXPECT_LT(refined, 1e-13);
  EXPECT_LE(refined, plain);
  EXPECT_LT((x - x_true).norm() / x_true.norm(), 1e-9);
  EXPECT_EQ(solver.backend_name(), have_suitesparse() ? "cholmod_ldlt_nesdis" : "eigen_simplicial_ldlt_amd");
}

TEST(SparseSolver, OrderingChoiceKeepsTheSolutionAndReportsFactorStats) {
  // 2D grid Laplacian (n = 20 x 20): every ordering gives the same solution; CHOLMOD reports
  // nnz(L) >= nnz(tril(A)) and a positive flop count after analyze().
  const int g = 20, n = g * g;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      const int p = i * g + j;
      t.emplace_back(p, p, 4.1);
      if (i > 0) t.emplace_back(p, p - g, -1.0);
      if (i + 1 < g) t.emplace_back(p, p + g, -1.0);
      if (j > 0) t.emplace_back(p, p - 1, -1.0);
      if (j + 1 < g) t.emplace_back(p, p + 1, -1.0);
    }
  SparseMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
  const Eigen::VectorXd b = a * x_true;
  for (SparseOrdering o : {SparseOrdering::automatic, SparseOrdering::amd, SparseOrdering::metis, SparseOrdering::nesdis}) {
    SparseSolver solver(SolverKind::spd);
    solver.set_ordering(o);
    solver.compute(a);
    EXPECT_LT((solver.solve(b) - x_true).norm() / x_true.norm(), 1e-12);
    const FactorStats st = solver.stats();
    if (have_suitesparse()) {
      EXPECT_GE(st.nnz_factor, (a.nonZeros() + n) / 2.0);
      EXPECT_GT(st.flops, st.nnz_factor);
      EXPECT_TRUE(st.supernodal);
    } else {
      EXPECT_EQ(st.nnz_factor, 0.0);
    }
  }
  EXPECT_FALSE(blas_backend().empty());
}

TEST(SparseSolver, EmptySystemSolvesToAnEmptyVector) {
  // All unknowns fixed (quantize on an all-feature octahedron): 0 x 0 systems must not crash.
  for (SolverKind kind : {SolverKind::spd, SolverKind::symmetric_indefinite, SolverKind::general}) {
    SparseSolver solver(kind);
    SparseMatrix a(0, 0);
    solver.compute(a);
    EXPECT_EQ(solver.solve(Eigen::VectorXd(0)).size(), 0);
    // The same solver still works on a non-empty system afterwards.
    SparseMatrix b = laplacian_1d(5, 1.0);
    solver.compute(b);
    const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
    EXPECT_LT((solver.solve(Eigen::VectorXd(b * x_true)) - x_true).norm(), 1e-12);
  }
}
