// Exact linear-constraint eliminator (core/variable_reducer.h).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/variable_reducer.h"

namespace rsp::core {
namespace {

using Row = std::vector<VariableReducer::Term>;

TEST(VariableReducer, RandomIntegerRowsAreSatisfiedExactly) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> var(0, 39), coef(-2, 2), val(-5, 5);
  const int n = 40;
  VariableReducer red(n);
  std::vector<Row> rows;
  std::vector<double> rhs;
  // A consistent system: pick a hidden solution with integer entries.
  Eigen::VectorXd hidden(n);
  for (int i = 0; i < n; ++i) hidden[i] = val(rng);
  int eliminated = 0, redundant = 0;
  for (int r = 0; r < 30; ++r) {
    Row row;
    for (int k = 0; k < 4; ++k) row.emplace_back(var(rng), coef(rng));
    double d = 0;
    for (auto& t : row) d += t.second * hidden[t.first];
    const RowResult res = red.add_equality(row, d, r);
    ASSERT_NE(res.status, RowStatus::inconsistent) << "row " << r;
    (res.status == RowStatus::eliminated ? eliminated : redundant)++;
    rows.push_back(row);
    rhs.push_back(d);
  }
  // Rank of the dense constraint matrix equals the number of eliminated variables.
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(30, n);
  for (int r = 0; r < 30; ++r)
    for (auto& t : rows[r]) c(r, t.first) += t.second;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(c);
  EXPECT_EQ(lu.rank(), eliminated);
  EXPECT_EQ(red.num_free(), n - eliminated);
  EXPECT_EQ(red.num_redundant(), redundant);
  Eigen::SparseMatrix<double> t;
  Eigen::VectorXd x0;
  red.build(t, x0);
  ASSERT_EQ(t.rows(), n);
  ASSERT_EQ(t.cols(), red.num_free());
  // Every y gives a solution: C (T y + x0) = d.
  std::uniform_real_distribution<double> uy(-10, 10);
  Eigen::VectorXd y(red.num_free());
  for (int i = 0; i < y.size(); ++i) y[i] = uy(rng);
  const Eigen::VectorXd x = t * y + x0;
  EXPECT_LT((red.expand(y) - x).cwiseAbs().maxCoeff(), 1e-13);
  for (int r = 0; r < 30; ++r) EXPECT_NEAR(c.row(r).dot(x), rhs[r], 1e-11) << r;
  // T has full column rank (the parametrization is one-to-one).
  const Eigen::MatrixXd tdense(t);
  Eigen::FullPivLU<Eigen::MatrixXd> lut(tdense);
  EXPECT_EQ(lut.rank(), red.num_free());
}

// A seam chain (x1_{k+1} - x1_k) = R (x0_{k+1} - x0_k) with a 90 degree rotation: expressions
// telescope, so no fill-in grows along the chain and the result is exact.
TEST(VariableReducer, SeamChainTelescopesWithoutFill) {
  const int len = 200;  // copies per side, 2 coordinates each
  auto xi = [&](int side, int k, int comp) { return 2 * (side * len + k) + comp; };
  VariableReducer red(4 * len);
  const double rot[2][2] = {{0, -1}, {1, 0}};
  for (int k = 0; k + 1 < len; ++k)
    for (int r = 0; r < 2; ++r) {
      Row row = {{xi(1, k + 1, r), 1.0}, {xi(1, k, r), -1.0}};
      for (int q = 0; q < 2; ++q) {
        row.emplace_back(xi(0, k + 1, q), -rot[r][q]);
        row.emplace_back(xi(0, k, q), rot[r][q]);
      }
      ASSERT_EQ(red.add_equality(row, 0.0, k).status, RowStatus::eliminated);
    }
  size_t max_terms = 0;
  for (int v = 0; v < red.num_variables(); ++v) max_terms = std::max(max_terms, red.expression(v, nullptr).size());
  EXPECT_LE(max_terms, 6u);
  EXPECT_EQ(red.num_free(), 4 * len - 2 * (len - 1));
  // Coefficients stay exact integers.
  Eigen::SparseMatrix<double> t;
  Eigen::VectorXd x0;
  red.build(t, x0);
  for (int k = 0; k < t.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(t, k); it; ++it)
      EXPECT_EQ(it.value(), std::round(it.value()));
  EXPECT_EQ(x0.cwiseAbs().maxCoeff(), 0.0);
}

TEST(VariableReducer, RedundantAndInconsistentRowsAreReported) {
  VariableReducer red(3);
  EXPECT_EQ(red.add_equality({{0, 1}, {1, -1}}, 0.0, 10).status, RowStatus::eliminated);  // x0 = x1
  EXPECT_EQ(red.add_equality({{1, 1}, {2, -1}}, 1.0, 11).status, RowStatus::eliminated);  // x1 = x2 + 1
  // x0 - x2 = 1 follows from the two rows: redundant.
  const RowResult dup = red.add_equality({{0, 1}, {2, -1}}, 1.0, 12);
  EXPECT_EQ(dup.status, RowStatus::redundant);
  EXPECT_NEAR(dup.residual, 0.0, 1e-15);
  // x0 - x2 = 2 contradicts them: inconsistent, residual 1, blames rows 10 and/or 11.
  const RowResult bad = red.add_equality({{0, 1}, {2, -1}}, 2.0, 13);
  EXPECT_EQ(bad.status, RowStatus::inconsistent);
  EXPECT_NEAR(std::abs(bad.residual), 1.0, 1e-15);
  EXPECT_FALSE(bad.conflicting_tags.empty());
  for (int tag : bad.conflicting_tags) EXPECT_TRUE(tag == 10 || tag == 11) << tag;
  EXPECT_EQ(red.num_inconsistent(), 1);
  EXPECT_EQ(red.inconsistent_tags(), std::vector<int>{13});
  EXPECT_EQ(red.num_free(), 1);
  EXPECT_EQ(red.num_redundant(), 1);
}

TEST(VariableReducer, FixVariableDeterminesDependents) {
  VariableReducer red(4);
  red.set_priority(3, 5);  // keep x3 free as long as possible
  ASSERT_EQ(red.add_equality({{0, 1}, {3, -2}}, 0.0).eliminated_variable, 0);  // unit pivot x0
  ASSERT_EQ(red.add_equality({{1, 1}, {2, 1}, {3, 1}}, 3.0).status, RowStatus::eliminated);
  EXPECT_FALSE(red.is_determined(0));
  EXPECT_EQ(red.fix_variable(3, 1.5, 7).status, RowStatus::eliminated);
  EXPECT_TRUE(red.is_determined(0));
  double c = 0;
  EXPECT_TRUE(red.expression(0, &c).empty());
  EXPECT_DOUBLE_EQ(c, 3.0);
  EXPECT_EQ(red.fix_variable(3, 2.0, 8).status, RowStatus::inconsistent);  // already 1.5
  EXPECT_EQ(red.fix_variable(0, 3.0, 9).status, RowStatus::redundant);
}

// try_add_equality: a row over the fill limit is deferred and leaves the reducer unchanged; the same
// row fits a larger limit; reduce() substitutes without eliminating.
TEST(VariableReducer, TryAddDefersOverTheFillLimit) {
  VariableReducer red(6);
  ASSERT_EQ(red.add_equality({{0, 1}, {1, -1}, {2, -1}}, 1.0, 1).eliminated_variable, 2);  // x2 = x0 - x1 - 1
  const int free_before = red.num_free(), rows_before = red.num_rows_added();
  // x3 + x2 + x4 + x5 = 0 -> x3 + x0 - x1 + x4 + x5 = 1: 5 terms, pivot expression has 4.
  const Row row = {{3, 1}, {2, 1}, {4, 1}, {5, 1}};
  const RowResult deferred = red.try_add_equality(row, 0.0, 2, FillLimit{3, 100});
  EXPECT_EQ(deferred.status, RowStatus::deferred);
  EXPECT_EQ(red.num_free(), free_before);
  EXPECT_EQ(red.num_rows_added(), rows_before);
  double e = 0;
  const Row reduced = red.reduce(row, 0.0, &e);
  EXPECT_EQ(reduced, (Row{{0, 1}, {1, -1}, {3, 1}, {4, 1}, {5, 1}}));
  EXPECT_EQ(e, 1.0);
  // The fill bound counts users: x0 is used by x2's expression.
  const RowResult ok = red.try_add_equality(row, 0.0, 2, FillLimit{4, 100});
  ASSERT_EQ(ok.status, RowStatus::eliminated);
  EXPECT_EQ(red.num_free(), free_before - 1);
  // A redundant row is recognised even with a zero limit.
  EXPECT_EQ(red.try_add_equality({{2, 1}, {0, -1}, {1, 1}}, -1.0, 3, FillLimit{0, 0}).status, RowStatus::redundant);
  EXPECT_EQ(red.try_add_equality({{2, 1}, {0, -1}, {1, 1}}, 5.0, 4, FillLimit{0, 0}).status,
            RowStatus::inconsistent);
  EXPECT_EQ(red.inconsistent_tags(), std::vector<int>{4});
}

// power_of_two_pivots: 2 x0 = x1 pivots on x0 (exact division) even when x1 has a unit coefficient
// but a higher priority; without the option the unit coefficient wins.
TEST(VariableReducer, PowerOfTwoPivotsAreOptIn) {
  ReducerOptions opt;
  opt.power_of_two_pivots = true;
  VariableReducer a(2, opt), b(2);
  for (VariableReducer* r : {&a, &b}) r->set_priority(1, 3);
  EXPECT_EQ(a.add_equality({{0, 2}, {1, -1}}, 3.0).eliminated_variable, 0);
  double c = 0;
  EXPECT_EQ(a.expression(0, &c), (Row{{1, 0.5}}));
  EXPECT_EQ(c, 1.5);
  EXPECT_EQ(b.add_equality({{0, 2}, {1, -1}}, 3.0).eliminated_variable, 1);
  EXPECT_EQ(b.expression(1, &c), (Row{{0, 2.0}}));
  EXPECT_EQ(c, -3.0);
}

}  // namespace
}  // namespace rsp::core
