// More quad metrics with answers known in closed form: statistics over a mixed mesh, the histogram
// bins, quad fraction, boundary irregular vertices of an L shape, one-sided distances, the
// vertex-to-surface distance and the target ratio.
#include <gtest/gtest.h>

#include <cmath>

#include "core/mesh_generators.h"
#include "extract/quad_metrics.h"

namespace rsp::testing {
namespace {

using extract::compute_quad_metrics;
using extract::QuadMesh;

// n x m quads of size h on [0, n h] x [0, m h]; quads with column index >= shear_from are sheared
// by x += shear * (y - row base) (each such quad is a parallelogram with angle atan(shear) off 90).
QuadMesh rect_grid(int n, int m, double h = 1.0) {
  QuadMesh q;
  q.vertices.resize((n + 1) * (m + 1), 3);
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) q.vertices.row(j * (n + 1) + i) = Eigen::RowVector3d(i * h, j * h, 0.0);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      q.quads.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  return q;
}

TEST(QuadMetricsKnown, MixedDeviationsGiveExactMedianMeanP95AndHistogram) {
  // 10 separate unit quads: 6 squares, 3 with one corner pulled (deviation d1), 1 sheared by d2.
  QuadMesh q;
  std::vector<double> expected;
  auto add = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    const int base = q.num_vertices();
    q.vertices.conservativeResize(base + 4, 3);
    q.vertices.row(base) = a.transpose();
    q.vertices.row(base + 1) = b.transpose();
    q.vertices.row(base + 2) = c.transpose();
    q.vertices.row(base + 3) = d.transpose();
    q.quads.push_back({base, base + 1, base + 2, base + 3});
  };
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d o(3.0 * k, 0, 0);
    add(o, o + Eigen::Vector3d(1, 0, 0), o + Eigen::Vector3d(1, 1, 0), o + Eigen::Vector3d(0, 1, 0));
  }
  const double s1 = 0.2, s2 = 1.0;  // parallelograms: deviation atan(s)
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d o(3.0 * k, 5, 0);
    add(o, o + Eigen::Vector3d(1, 0, 0), o + Eigen::Vector3d(1 + s1, 1, 0), o + Eigen::Vector3d(s1, 1, 0));
  }
  const Eigen::Vector3d o(0, 10, 0);
  add(o, o + Eigen::Vector3d(1, 0, 0), o + Eigen::Vector3d(1 + s2, 1, 0), o + Eigen::Vector3d(s2, 1, 0));
  const double d1 = std::atan(s1) * 180 / M_PI, d2 = 45.0;  // 11.31 and 45 degrees
  const auto m = compute_quad_metrics(q, core::make_grid(2, 2), {}, {20});
  EXPECT_EQ(m.num_faces, 10);
  EXPECT_DOUBLE_EQ(m.face_count_ratio, 0.5);
  EXPECT_NEAR(m.angle_deviation_median, 0.0, 1e-9);  // 5th and 6th of 10 sorted values are squares
  EXPECT_NEAR(m.angle_deviation_mean, (3 * d1 + d2) / 10, 1e-9);
  EXPECT_NEAR(m.angle_deviation_p95, d2, 1e-9);      // nearest rank ceil(9.5) = 10th value
  EXPECT_NEAR(m.angle_deviation_max, d2, 1e-9);
  ASSERT_EQ(m.angle_deviation_histogram.size(), 18u);
  EXPECT_EQ(m.angle_deviation_histogram[0], 6);
  EXPECT_EQ(m.angle_deviation_histogram[2], 3);      // 10..15 degrees
  EXPECT_EQ(m.angle_deviation_histogram[9], 1);      // 45 degrees starts bin [45, 50)
  int total = 0;
  for (int c : m.angle_deviation_histogram) total += c;
  EXPECT_EQ(total, 10);
  EXPECT_NEAR(m.scaled_jacobian_min, 1.0 / std::sqrt(2.0), 1e-12);  // sin(45 deg)
  EXPECT_NEAR(m.scaled_jacobian_mean, (6 + 3 / std::sqrt(1 + s1 * s1) + 1 / std::sqrt(2.0)) / 10, 1e-12);
  EXPECT_EQ(m.num_vertices, 40);
  EXPECT_EQ(m.boundary_vertices, 40);
  EXPECT_EQ(m.boundary_irregular, 40);  // every vertex has valence 2
  EXPECT_EQ(m.euler_output, 10);        // 10 separate disks
  EXPECT_EQ(m.boundary_loops_output, 10);
}

TEST(QuadMetricsKnown, HistogramBinWidthAndTheLastBinHolds90) {
  QuadMesh q = rect_grid(1, 1);
  q.vertices.row(2) = Eigen::RowVector3d(1, 0, 0) + Eigen::RowVector3d(1e-9, 1e-9, 0);  // corner 1 folds to ~0 deg
  extract::MetricsOptions o;
  o.histogram_bin_degrees = 30.0;
  const auto m = compute_quad_metrics(q, core::make_grid(1, 1), {}, o);
  ASSERT_EQ(m.angle_deviation_histogram.size(), 3u);
  EXPECT_NEAR(m.angle_deviation_max, 90.0, 1e-3);
  EXPECT_EQ(m.angle_deviation_histogram[2], 1);
  EXPECT_DOUBLE_EQ(m.angle_histogram_bin_degrees, 30.0);
}

TEST(QuadMetricsKnown, QuadFractionCountsFacesWithRepeatedVertices) {
  QuadMesh q = rect_grid(4, 1);
  q.quads[3] = {3, 4, 9, 3};  // degenerate: repeats vertex 3
  const auto m = compute_quad_metrics(q, core::make_grid(4, 1, 4.0, 1.0), {}, {0});
  EXPECT_DOUBLE_EQ(m.quad_fraction, 0.75);
  EXPECT_EQ(m.target_faces, 0);
  EXPECT_EQ(m.face_count_ratio, 0.0);  // no target
}

TEST(QuadMetricsKnown, LShapeHasFiveConvexAndOneConcaveBoundaryIrregular) {
  // 2 x 2 grid of unit quads minus the top-right one: an L of 3 quads.
  QuadMesh q = rect_grid(2, 2);
  q.quads.pop_back();
  const auto m = compute_quad_metrics(q, core::make_grid(2, 2, 2.0, 2.0), {}, {});
  EXPECT_EQ(m.num_vertices, 8);
  EXPECT_EQ(m.interior_vertices, 0);
  EXPECT_EQ(m.boundary_vertices, 8);
  // Valence 2 at the 5 convex corners, 4 at the concave corner (1,1), 3 at (1,0) and (0,1).
  EXPECT_EQ(m.boundary_irregular, 6);
  EXPECT_EQ(m.euler_output, 1);
  EXPECT_EQ(m.boundary_loops_output, 1);
}

TEST(QuadMetricsKnown, OneSidedDistancesOfAHalfCover) {
  // Quads cover [0, 1] x [0, 2] of the input [0, 2] x [0, 2]: quad -> input is 0, input -> quad is
  // the distance of the far edge x = 2 to the quads: 1, relative to the diagonal 2 sqrt(2).
  const QuadMesh q = rect_grid(1, 2);
  const auto m = compute_quad_metrics(q, core::make_grid(4, 4, 2.0, 2.0), {}, {});
  EXPECT_LT(m.hausdorff_quad_to_input, 1e-12);
  EXPECT_NEAR(m.hausdorff_input_to_quad, 1.0 / (2 * std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(m.hausdorff, m.hausdorff_input_to_quad, 0.0);
  EXPECT_LT(m.vertex_distance_max, 1e-15);
}

TEST(QuadMetricsKnown, VertexDistanceIsTheOffset) {
  QuadMesh q = rect_grid(2, 2, 0.5);
  q.vertices(4, 2) = 0.03;  // the centre vertex lifted
  const auto m = compute_quad_metrics(q, core::make_grid(2, 2), {}, {});
  EXPECT_NEAR(m.vertex_distance_max, 0.03 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(m.hausdorff_quad_to_input, 0.03 / std::sqrt(2.0), 1e-12);
}

}  // namespace
}  // namespace rsp::testing
