// Exact orientation predicate against 128-bit integer arithmetic on near-collinear points.
#include <gtest/gtest.h>

#include <random>

#include "core/exact_predicates.h"

namespace rsp::core {
namespace {
using Eigen::Vector2d;

TEST(ExactOrient2d, MatchesIntegerArithmeticOnNearCollinearPoints) {
  // Integer coordinates up to 2^55 (exact as doubles after rounding); the exact determinant of the
  // rounded points in 128-bit integers. Near-collinear triples defeat plain double arithmetic.
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<long long> big(-(1LL << 50), 1LL << 50), small(-3, 3);
  int naive_wrong = 0, zeros = 0;
  for (int t = 0; t < 20000; ++t) {
    const long long ax = big(rng), ay = big(rng), dx = 4 * big(rng), dy = 4 * big(rng);
    const long long m = small(rng) + 5;
    const Vector2d a(static_cast<double>(ax), static_cast<double>(ay));
    const Vector2d b(static_cast<double>(ax + dx), static_cast<double>(ay + dy));
    const Vector2d c(static_cast<double>(ax + m * dx + small(rng)), static_cast<double>(ay + m * dy + small(rng)));
    auto ll = [](double x) { return static_cast<__int128>(static_cast<long long>(x)); };
    const __int128 det = (ll(b.x()) - ll(a.x())) * (ll(c.y()) - ll(a.y())) -
                         (ll(b.y()) - ll(a.y())) * (ll(c.x()) - ll(a.x()));
    const int exact = det > 0 ? 1 : (det < 0 ? -1 : 0);
    ASSERT_EQ(orient2d_sign(a, b, c), exact) << t;
    const double nd = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    naive_wrong += (nd > 0 ? 1 : (nd < 0 ? -1 : 0)) != exact;
    zeros += exact == 0;
  }
  EXPECT_GT(naive_wrong, 0);  // the test set does defeat plain double arithmetic
  EXPECT_GT(zeros, 0);
  EXPECT_EQ(orient2d_sign({0, 0}, {1, 0}, {0, 1}), 1);
  EXPECT_EQ(orient2d_sign({0, 0}, {0, 1}, {1, 0}), -1);
}

}  // namespace
}  // namespace rsp::core
