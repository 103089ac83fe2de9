// ReducedSolver (quantize/reduced_solve.h): a sequence of reduced systems x = T y + x0 whose reducer only
// eliminates more variables (the rounded batches of greedy_rounding.cpp), solved with the pivot order of
// the first factorization, gives the solutions of a fresh factorization (solve_reduced) to 1e-10 and
// satisfies the reduced optimality condition T^T (A x - b) = 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/sparse_solver.h"
#include "core/variable_reducer.h"
#include "quantize/quantize.h"
#include "quantize/reduced_solve.h"
#include "tests/support/seamless_map_generators.h"

using namespace rsp;
using core::SparseMatrix;
using core::VariableReducer;

namespace {

// Energy of a 2D grid: sum over grid edges |x_j - x_i - g_ij|^2 for two coordinates per node plus a
// gauge term (the form of greedy_rounding.cpp's assemble_energy). Variable 2 node + k.
struct GridEnergy {
  SparseMatrix a;
  Eigen::VectorXd b;
  int nx, ny;
};

GridEnergy grid_energy(int nx, int ny, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3), w(0.5, 2.0);
  const int n = 2 * nx * ny;
  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  auto id = [nx](int i, int j) { return j * nx + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (i + di >= nx || j + dj >= ny) continue;
        const int p = id(i, j), q = id(i + di, j + dj);
        const double we = w(rng);
        for (int k = 0; k < 2; ++k) {
          const double g = (k == 0 ? di : dj) * 1.7 + u(rng);
          const int vp = 2 * p + k, vq = 2 * q + k;
          t.emplace_back(vp, vp, we);
          t.emplace_back(vq, vq, we);
          t.emplace_back(vp, vq, -we);
          t.emplace_back(vq, vp, -we);
          b[vq] += we * g;
          b[vp] -= we * g;
        }
      }
  // gauge term 1e-3 (greedy_rounding.cpp uses 1e-9 of the mean weight): a well-conditioned system, so
  // that two pivot orders agree to round-off (with 1e-9 the free translation amplifies it to ~1e-8)
  for (int v = 0; v < n; ++v) t.emplace_back(v, v, 1e-3);
  GridEnergy e{SparseMatrix(n, n), b, nx, ny};
  e.a.setFromTriplets(t.begin(), t.end());
  return e;
}

// Relative difference of the two solves and the reduced gradient of the reused one.
struct Compare {
  double difference = 0, gradient = 0;
};

Compare compare(quantize::ReducedSolver& solver, const GridEnergy& e, const VariableReducer& red) {
  SparseMatrix t;
  Eigen::VectorXd x0;
  red.build(t, x0);
  const Eigen::VectorXd y = solver.solve(e.a, e.b, t, x0, red.free_variables());
  const Eigen::VectorXd y_fresh = quantize::solve_reduced(e.a, e.b, t, x0);
  const Eigen::VectorXd x = t * y + x0;
  const Eigen::VectorXd g = t.transpose() * (e.a * x - e.b);
  return {(y - y_fresh).norm() / std::max(1.0, y_fresh.norm()), g.norm() / std::max(1.0, e.b.norm())};
}

}  // namespace

TEST(ReducedSolver, ReusedOrderingMatchesFreshFactorizationWhileVariablesAreEliminated) {
  const GridEnergy e = grid_energy(19, 14, 3);
  const int n = static_cast<int>(e.a.rows());
  VariableReducer red(n);
  // A "seam": the u coordinates of the first and the last column differ by a free translation,
  // expressed through node pairs (couples far-apart variables, like the cut constraints).
  for (int j = 1; j < e.ny; ++j) {
    const int a0 = 2 * (j * e.nx), b0 = 2 * (j * e.nx + e.nx - 1), a1 = 2 * ((j - 1) * e.nx), b1 = 2 * ((j - 1) * e.nx + e.nx - 1);
    red.add_equality({{b0, 1.0}, {a0, -1.0}, {b1, -1.0}, {a1, 1.0}}, 0.0);
  }
  quantize::ReducedSolver solver;
  Compare c = compare(solver, e, red);
  EXPECT_LT(c.difference, 1e-10);
  EXPECT_LT(c.gradient, 1e-9);
  // Batches: fix coordinates to integers (cones), tie pairs of nodes across the grid (translations).
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int fixed_rows = 0;
  for (int batch = 0; batch < 6; ++batch) {
    for (int r = 0; r < 25; ++r) {
      const int v = pick(rng);
      if (red.is_determined(v)) continue;
      if (red.fix_variable(v, static_cast<double>(batch + r % 5)).status == core::RowStatus::eliminated) ++fixed_rows;
    }
    for (int r = 0; r < 5; ++r) {
      const int v = pick(rng), w = pick(rng);
      if (v % 2 != w % 2 || v == w) continue;
      red.add_equality({{v, 1.0}, {w, -1.0}}, 1.0 + r);
    }
    c = compare(solver, e, red);
    EXPECT_LT(c.difference, 1e-10) << "batch " << batch;
    EXPECT_LT(c.gradient, 1e-9) << "batch " << batch;
  }
  EXPECT_GT(fixed_rows, 100);
  EXPECT_EQ(solver.stats().solves, 7);
  if (core::have_suitesparse()) {
    EXPECT_EQ(solver.stats().fresh_orderings, 1);  // only the first solve ordered
    EXPECT_GT(solver.stats().nnz_factor_first, solver.stats().nnz_factor_last);
  }
}

TEST(ReducedSolver, NewFreeVariableFallsBackToAFreshOrdering) {
  const GridEnergy e = grid_energy(9, 8, 7);
  const int n = static_cast<int>(e.a.rows());
  VariableReducer fewer(n);
  for (int v = 0; v < n; v += 7) fewer.fix_variable(v, 0.5 * v);
  quantize::ReducedSolver solver;
  EXPECT_LT(compare(solver, e, fewer).difference, 1e-10);
  // A reducer in which variable 0 is free again (not in the stored order): a fresh ordering.
  VariableReducer all(n);
  all.fix_variable(3, 1.0);
  const Compare c = compare(solver, e, all);
  EXPECT_LT(c.difference, 1e-10);
  EXPECT_LT(c.gradient, 1e-9);
  EXPECT_EQ(solver.stats().solves, 2);
  if (core::have_suitesparse()) EXPECT_EQ(solver.stats().fresh_orderings, 2);
  // Off: every solve orders afresh.
  quantize::ReducedSolver plain(false);
  compare(plain, e, fewer);
  compare(plain, e, fewer);
  EXPECT_EQ(plain.stats().fresh_orderings, 2);
}

// The whole stage with and without the reused ordering: the same integer-grid map (the solves differ by
// round-off only, far below the rounding decisions).
TEST(ReducedSolver, QuantizeGivesTheSameMapWithAndWithoutOrderingReuse) {
  for (const bool box : {true, false}) {
    const quantize::SeamlessMap m = box ? rsp::testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 0.05), 1.0)
                                        : rsp::testing::make_grid_seamless_map(6, 6, 1.0, 1.0, 1.0, 3, 0.2);
    quantize::QuantizeOptions o;
    if (box) o.target_faces = 10;
    else o.uv_scale = 3.3;
    o.reuse_solver_ordering = true;  // not the default
    const quantize::QuantizeResult with = quantize::quantize_seamless_map(m, o);
    o.reuse_solver_ordering = false;
    const quantize::QuantizeResult without = quantize::quantize_seamless_map(m, o);
    ASSERT_TRUE(with.validity.valid);
    EXPECT_EQ(with.report.scale_steps, without.report.scale_steps);
    EXPECT_EQ(with.report.num_rounding_solves, without.report.num_rounding_solves);
    ASSERT_EQ(with.igm.corner_uv.size(), without.igm.corner_uv.size());
    EXPECT_GT(with.igm.corner_uv.size(), 0u);
    // integer corners (cones, iso-lines) identical, free ones equal up to round-off
    double max_difference = 0.0;
    int integer_corners = 0;
    for (size_t k = 0; k < with.igm.corner_uv.size(); ++k) {
      const Eigen::Vector2d p = with.igm.corner_uv[k], q = without.igm.corner_uv[k];
      max_difference = std::max(max_difference, (p - q).cwiseAbs().maxCoeff());
      if (p.x() == std::round(p.x()) && p.y() == std::round(p.y())) {
        ++integer_corners;
        EXPECT_EQ(p, q) << k;
      }
    }
    EXPECT_LT(max_difference, 1e-10);
    EXPECT_GT(integer_corners, 0);
    EXPECT_EQ(with.report.expected_quads, without.report.expected_quads);
  }
}
