// Scaled Jacobian of quads (extract/quad_metrics.h, Verdict's definition) on quads with values
// derived by hand, and the repair of inverted quads (extract/untangle_quads.h) on a flat sheet.
#include <gtest/gtest.h>

#include <cmath>

#include "extract/quad_metrics.h"
#include "extract/untangle_quads.h"

namespace rsp::testing {
namespace {

using Eigen::Vector3d;
using extract::quad_scaled_jacobian;

// Rotation about a generic axis: the value must not depend on the placement in 3D.
Eigen::Matrix3d some_rotation() {
  return Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
}

double sj(const std::array<Vector3d, 4>& P, bool rotate = false) {
  const Eigen::Matrix3d R = rotate ? some_rotation() : Eigen::Matrix3d::Identity();
  const Vector3d t(0.3, -2.0, 5.0);
  return quad_scaled_jacobian(R * P[0] + t, R * P[1] + t, R * P[2] + t, R * P[3] + t);
}

TEST(ScaledJacobian, PlanarConvexQuadIsTheSmallestCornerSine) {
  // (0,0) (2,0) (3,2) (0,1): corner sines by 2D cross products.
  const std::array<Vector3d, 4> P = {Vector3d(0, 0, 0), Vector3d(2, 0, 0), Vector3d(3, 2, 0), Vector3d(0, 1, 0)};
  // corner 0: (2,0) x (0,1) -> 1; corner 1: (1,2) x (-2,0) = 4 / (sqrt5 * 2);
  // corner 2: (-3,-1) x (-1,-2) = 5 / (sqrt10 sqrt5); corner 3: (0,-1) x (3,1) = 3 / sqrt10.
  const double expected = std::min({1.0, 4 / (std::sqrt(5.0) * 2), 5 / (std::sqrt(10.0) * std::sqrt(5.0)),
                                    3 / std::sqrt(10.0)});
  EXPECT_NEAR(sj(P), expected, 1e-14);
  EXPECT_NEAR(sj(P, true), expected, 1e-14);
  const std::array<Vector3d, 4> square = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(1, 1, 0), Vector3d(0, 1, 0)};
  EXPECT_NEAR(sj(square, true), 1.0, 1e-14);
}

TEST(ScaledJacobian, ArrowQuadIsNegative) {
  // (0,0) (2,1) (0,2) (1,1): ccw (area 1), corner 3 reflex: (-1,-1) x (-1,1) / 2 = -1.
  const std::array<Vector3d, 4> P = {Vector3d(0, 0, 0), Vector3d(2, 1, 0), Vector3d(0, 2, 0), Vector3d(1, 1, 0)};
  EXPECT_NEAR(sj(P), -1.0, 1e-14);
  EXPECT_NEAR(sj(P, true), -1.0, 1e-14);
}

TEST(ScaledJacobian, SelfIntersectingQuadIsNegative) {
  // (0,0) (2,0) (0,2) (1,3): edges 1-2 and 3-0 cross; normal (P2-P0)x(P3-P1) = +z.
  // Corners: 6/(2 sqrt10), 4/(sqrt8 2), -4/(sqrt2 sqrt8) = -1, -2/(sqrt10 sqrt2).
  const std::array<Vector3d, 4> P = {Vector3d(0, 0, 0), Vector3d(2, 0, 0), Vector3d(0, 2, 0), Vector3d(1, 3, 0)};
  EXPECT_NEAR(sj(P), -1.0, 1e-14);
  const std::array<Vector3d, 4> Q = {Vector3d(0, 0, 0), Vector3d(2, 0, 0), Vector3d(0, 2, 0), Vector3d(0.5, 3, 0)};
  // corner 3 of Q: (-0.5,-3) x (-0.5,-1) = 0.5 - 1.5 = -1 over sqrt(9.25) sqrt(1.25); corner 2: (0.5,1) x (2,-2).
  const double c2 = (0.5 * -2 - 1 * 2) / (std::sqrt(1.25) * std::sqrt(8.0));
  const double c3 = -1.0 / (std::sqrt(9.25) * std::sqrt(1.25));
  EXPECT_NEAR(sj(Q, true), std::min(c2, c3), 1e-14);
}

TEST(ScaledJacobian, SquareFoldedAlongADiagonalIsTheCosineOfTheFold) {
  // Diagonal 0-2 on the x axis, the halves lifted by phi: every corner gives cos(phi) against
  // the quad normal (P2-P0) x (P3-P1) = +z (hand computation, not the code's formula).
  for (double phi : {0.0, 0.3, M_PI / 3, 1.4}) {
    const std::array<Vector3d, 4> P = {Vector3d(-1, 0, 0), Vector3d(0, -std::cos(phi), std::sin(phi)),
                                       Vector3d(1, 0, 0), Vector3d(0, std::cos(phi), std::sin(phi))};
    EXPECT_NEAR(sj(P, true), std::cos(phi), 1e-14) << phi;
  }
}

TEST(ScaledJacobian, MetricsCountInvertedQuads) {
  extract::QuadMesh qm;
  qm.vertices.resize(7, 3);
  qm.vertices << 0, 0, 0, 2, 1, 0, 0, 2, 0, 1, 1, 0, 3, 0, 0, 4, 0, 0, 4, 1, 0;
  qm.quads = {{0, 1, 2, 3}, {4, 5, 6, 1}};  // the arrow quad and a convex one
  core::Mesh in;
  in.vertices = qm.vertices;
  in.triangles.resize(1, 3);
  in.triangles << 0, 4, 2;
  const auto m = extract::compute_quad_metrics(qm, in);
  EXPECT_EQ(m.num_inverted_quads, 1);
  EXPECT_NEAR(m.scaled_jacobian_min, -1.0, 1e-14);
}

// A flat 3 x 3 quad grid on the square [0,3]^2 (vertex (i,j) = 4 j + i, also the surface vertex).
struct Sheet {
  core::Mesh surface;
  extract::QuadMesh qm;
};

Sheet make_sheet() {
  Sheet s;
  s.surface.vertices.resize(16, 3);
  s.qm.vertices.resize(16, 3);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) s.surface.vertices.row(4 * j + i) = Vector3d(i, j, 0).transpose();
  s.qm.vertices = s.surface.vertices;
  s.surface.triangles.resize(18, 3);
  int t = 0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const int a = 4 * j + i;
      s.surface.triangles.row(t++) << a, a + 1, a + 5;
      s.surface.triangles.row(t++) << a, a + 5, a + 4;
      s.qm.quads.push_back({a, a + 1, a + 5, a + 4});
    }
  s.qm.vertex_source.resize(16);
  for (int v = 0; v < 16; ++v) s.qm.vertex_source[v] = v;
  return s;
}

int count_inverted(const extract::QuadMesh& qm) {
  int n = 0;
  for (const auto& q : qm.quads)
    n += quad_scaled_jacobian(qm.vertices.row(q[0]).transpose(), qm.vertices.row(q[1]).transpose(),
                              qm.vertices.row(q[2]).transpose(), qm.vertices.row(q[3]).transpose()) < 0;
  return n;
}

TEST(UntangleQuads, FreeReflexVertexMovesBackOnTheSurface) {
  Sheet s = make_sheet();
  s.qm.vertices.row(10) = Vector3d(1.3, 1.3, 0).transpose();  // grid vertex (2,2) inside quad 4's triangle
  const int before = count_inverted(s.qm);
  ASSERT_GE(before, 1);
  const auto quads = s.qm.quads;
  const Eigen::MatrixX3d start = s.qm.vertices;
  const auto rep = extract::untangle_inverted_quads(s.qm, s.surface, {}, {});
  EXPECT_EQ(rep.inverted_before, before);
  EXPECT_EQ(rep.inverted_after, 0);
  EXPECT_EQ(count_inverted(s.qm), 0);
  EXPECT_GT(rep.min_scaled_jacobian_after, 0.0);
  EXPECT_LT(rep.min_scaled_jacobian_before, 0.0);
  EXPECT_EQ(s.qm.quads, quads);
  for (int v = 0; v < 16; ++v) {
    EXPECT_EQ(s.qm.vertices(v, 2), 0.0);  // on the plane
    EXPECT_GE(s.qm.vertices(v, 0), 0.0);
    EXPECT_LE(s.qm.vertices(v, 0), 3.0);
    const bool boundary = v % 4 == 0 || v % 4 == 3 || v / 4 == 0 || v / 4 == 3;
    if (boundary) EXPECT_EQ((s.qm.vertices.row(v) - start.row(v)).norm(), 0.0) << v;
  }
}

TEST(UntangleQuads, FixedReflexVertexStaysAndItsNeighboursMove) {
  Sheet s = make_sheet();
  s.qm.vertices.row(10) = Vector3d(1.3, 1.3, 0).transpose();
  const Eigen::MatrixX3d start = s.qm.vertices;
  const auto rep = extract::untangle_inverted_quads(s.qm, s.surface, {}, {10});  // a "cone" at surface vertex 10
  EXPECT_GE(rep.inverted_before, 1);
  EXPECT_EQ(rep.inverted_after, 0);
  EXPECT_EQ((s.qm.vertices.row(10) - start.row(10)).norm(), 0.0);
  EXPECT_GT(rep.vertices_moved, 0);
  EXPECT_EQ(count_inverted(s.qm), 0);
}

TEST(UntangleQuads, NothingInvertedMovesNothing) {
  Sheet s = make_sheet();
  s.qm.vertices.row(5) = Vector3d(1.2, 0.9, 0).transpose();  // distorted but convex
  const Eigen::MatrixX3d start = s.qm.vertices;
  const auto rep = extract::untangle_inverted_quads(s.qm, s.surface, {}, {});
  EXPECT_EQ(rep.inverted_before, 0);
  EXPECT_EQ(rep.vertices_moved, 0);
  EXPECT_EQ((s.qm.vertices - start).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace rsp::testing
