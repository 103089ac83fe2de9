// SparseSolver::permutation() and SparseOrdering::natural (quantize/reduced_solve.h reuses the pivot
// order of one factorization for later systems): the order is a permutation of the rows, and a
// matrix permuted by it and factorized with the natural ordering gives the same solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "core/sparse_solver.h"

using namespace rsp::core;

namespace {

// 2D grid Laplacian (5-point) plus a small shift, nodes numbered row by row: SPD.
SparseMatrix grid_laplacian(int nx, int ny, double shift) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [nx](int i, int j) { return j * nx + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double diag = shift;
      for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int i2 = i + di, j2 = j + dj;
        if (i2 < 0 || j2 < 0 || i2 >= nx || j2 >= ny) continue;
        t.emplace_back(id(i, j), id(i2, j2), -1.0);
        diag += 1.0;
      }
      t.emplace_back(id(i, j), id(i, j), diag);
    }
  SparseMatrix a(nx * ny, nx * ny);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

}  // namespace

TEST(SparseSolverPermutation, PivotOrderIsAPermutationAndNaturalOrderReproducesTheSolve) {
  if (!have_suitesparse()) GTEST_SKIP() << "permutation() is CHOLMOD only";
  const SparseMatrix a = grid_laplacian(23, 17, 1e-3);
  const int n = static_cast<int>(a.rows());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b[i] = u(rng);

  SparseSolver fresh(SolverKind::spd);
  fresh.compute(a);
  const Eigen::VectorXd x = fresh.solve(b);
  const std::vector<int> p = fresh.permutation();
  ASSERT_EQ(static_cast<int>(p.size()), n);
  std::vector<int> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < n; ++i) ASSERT_EQ(sorted[i], i);
  // A fill-reducing order of a grid is not the row-by-row numbering.
  int moved = 0;
  for (int i = 0; i < n; ++i) moved += p[i] != i;
  EXPECT_GT(moved, n / 2);

  // a(p, p) with the natural order: same solution, and no more fill than CHOLMOD's own choice
  // on the permuted matrix needs (it is that choice, up to the postorder).
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm(n);
  for (int k = 0; k < n; ++k) perm.indices()[p[k]] = k;  // row p[k] -> k
  SparseMatrix ap;
  ap = a.twistedBy(perm);
  SparseSolver natural(SolverKind::spd);
  natural.set_ordering(SparseOrdering::natural);
  natural.compute(ap);
  const Eigen::VectorXd xp = natural.solve(Eigen::VectorXd(perm * b));
  const Eigen::VectorXd x2 = perm.inverse() * xp;
  EXPECT_LT((x2 - x).norm() / x.norm(), 1e-10);
  EXPECT_LE(natural.stats().nnz_factor, fresh.stats().nnz_factor * 1.0001);

  // The natural order on the unpermuted grid has much more fill (band of width nx).
  SparseSolver banded(SolverKind::spd);
  banded.set_ordering(SparseOrdering::natural);
  banded.compute(a);
  EXPECT_GT(banded.stats().nnz_factor, fresh.stats().nnz_factor);
  EXPECT_LT((banded.solve(b) - x).norm() / x.norm(), 1e-10);
}
