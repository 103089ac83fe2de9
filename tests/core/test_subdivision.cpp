// Loop and midpoint subdivision (core/subdivision.h): counts, topology, exact masks on a regular
// tetrahedron, boundary rules, planarity, and convergence of an icosahedron toward a smooth surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "core/subdivision.h"

using namespace rsp::core;

namespace {

Mesh regular_tetrahedron() {
  Mesh m;
  m.vertices.resize(4, 3);
  m.vertices << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;  // centroid at the origin
  m.triangles.resize(4, 3);
  m.triangles << 0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2;
  return m;
}

double radius_spread(const Mesh& m) {
  double lo = 1e300, hi = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double r = m.vertices.row(v).norm();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  return hi / lo - 1.0;
}

double max_normal_jump_deg(const Mesh& m) {
  const HalfedgeMesh t(m.triangles, m.num_vertices());
  auto normal = [&](int f) {
    const Vec3 a = m.vertices.row(m.triangles(f, 0)), b = m.vertices.row(m.triangles(f, 1)),
               c = m.vertices.row(m.triangles(f, 2));
    return Vec3((b - a).cross(c - a).normalized());
  };
  double worst = 0;
  for (int e = 0; e < t.num_edges(); ++e) {
    if (t.is_boundary_edge(e)) continue;
    const double c = normal(HalfedgeMesh::face(t.edge_h0(e))).dot(normal(HalfedgeMesh::face(t.edge_h1(e))));
    worst = std::max(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI);
  }
  return worst;
}

}  // namespace

TEST(Subdivision, CountsAndTopologyArePreserved) {
  for (const Mesh& m : {make_icosphere(1), make_torus(10, 6), make_open_cylinder(8, 3), make_disk(3)}) {
    const HalfedgeMesh t0(m.triangles, m.num_vertices());
    for (SubdivisionScheme s : {SubdivisionScheme::loop, SubdivisionScheme::midpoint}) {
      const Mesh d = subdivide(m, s);
      const HalfedgeMesh t1(d.triangles, d.num_vertices());
      EXPECT_EQ(d.num_vertices(), m.num_vertices() + t0.num_edges());
      EXPECT_EQ(d.num_faces(), 4 * m.num_faces());
      EXPECT_EQ(t1.num_edges(), 2 * t0.num_edges() + 3 * m.num_faces());
      EXPECT_EQ(t1.euler_characteristic(), t0.euler_characteristic());
      EXPECT_EQ(t1.num_boundary_loops(), t0.num_boundary_loops());
      EXPECT_EQ(t1.num_components(), 1);
    }
  }
  EXPECT_EQ(subdivide(make_icosphere(0), 3).num_faces(), 20 * 64);
  EXPECT_THROW(subdivide(make_icosphere(0), -1), Error);
}

TEST(Subdivision, LoopMasksOnARegularTetrahedron) {
  // Valence 3: beta = 3/16, so an even vertex becomes 7/16 v + 3/16 (sum of the others) = v / 4 (the
  // others sum to -v); an odd vertex is 3/8 (a + b) + 1/8 (c + d) = (a + b) / 4.
  const Mesh m = regular_tetrahedron();
  const Mesh d = subdivide(m);
  const HalfedgeMesh t(m.triangles, 4);
  for (int v = 0; v < 4; ++v) EXPECT_LE((d.vertices.row(v) - 0.25 * m.vertices.row(v)).norm(), 1e-15) << v;
  for (int e = 0; e < t.num_edges(); ++e) {
    const int h = t.edge_h0(e);
    const Eigen::RowVector3d expected = 0.25 * (m.vertices.row(t.from(h)) + m.vertices.row(t.to(h)));
    EXPECT_LE((d.vertices.row(4 + e) - expected).norm(), 1e-15) << e;
  }
  // Midpoint: old vertices fixed, edge points at midpoints.
  const Mesh mid = subdivide(m, SubdivisionScheme::midpoint);
  for (int v = 0; v < 4; ++v) EXPECT_EQ((mid.vertices.row(v) - m.vertices.row(v)).norm(), 0.0);
  const int h = t.edge_h0(0);
  EXPECT_LE((mid.vertices.row(4) - 0.5 * (m.vertices.row(t.from(h)) + m.vertices.row(t.to(h)))).norm(), 1e-15);
}

TEST(Subdivision, BoundaryRulesKeepAPlanarMeshPlanarAndItsBoundaryOnTheBoundary) {
  Mesh g = make_grid(5, 4, 1.0, 1.0, 0.2);
  const HalfedgeMesh t0(g.triangles, g.num_vertices());
  const Mesh d = subdivide(g);
  EXPECT_LE(d.vertices.col(2).cwiseAbs().maxCoeff(), 1e-15);
  // Boundary points depend on boundary points only: the unit square's sides are reproduced (except
  // at its four corners, which the boundary mask cuts off).
  const HalfedgeMesh t1(d.triangles, d.num_vertices());
  int on_sides = 0;
  for (int v = 0; v < d.num_vertices(); ++v) {
    if (!t1.is_boundary_vertex(v)) continue;
    if (v < g.num_vertices() && std::abs(g.vertices(v, 0) - 0.5) > 0.5 - 1e-12 && std::abs(g.vertices(v, 1) - 0.5) > 0.5 - 1e-12)
      continue;
    ++on_sides;
    const double x = d.vertices(v, 0), y = d.vertices(v, 1);
    const double side = std::min({std::abs(x), std::abs(x - 1.0), std::abs(y), std::abs(y - 1.0)});
    EXPECT_LE(side, 1e-12) << "boundary vertex " << v << " at " << x << ", " << y;
  }
  EXPECT_EQ(on_sides, 2 * 2 * (5 + 4) - 4);  // 36 boundary vertices after one level, minus 4 corners
  EXPECT_EQ(t1.num_boundary_loops(), 1);
  // The square's corner (0, 0) becomes 3/4 c + 1/8 (its two boundary neighbours) = (1/40, 1/32)
  // (grid spacing 1/5 by 1/4; corners are not jittered).
  EXPECT_NEAR(d.vertices(0, 0) + d.vertices(0, 1), 0.125 * (0.2 + 0.25), 1e-12);
}

TEST(Subdivision, LoopConvergesTowardASmoothSurface) {
  // Smoothness: the largest angle between the normals of two adjacent faces. The icosahedron has
  // 41.81 deg creases; Loop roughly halves the largest normal jump per level (smooth limit), the
  // midpoint scheme keeps the creases exactly. The Loop limit stays nearly round (radius spread).
  const Mesh ico = make_icosphere(0);
  const double d0 = max_normal_jump_deg(ico);
  EXPECT_NEAR(d0, 41.81, 0.01);
  const Mesh l1 = subdivide(ico), l2 = subdivide(l1), l3 = subdivide(l2);
  const double d1 = max_normal_jump_deg(l1), d2 = max_normal_jump_deg(l2), d3 = max_normal_jump_deg(l3);
  std::printf("  max normal jump: %.2f %.2f %.2f %.2f deg, radius spread level 3 %.4f\n", d0, d1, d2, d3,
              radius_spread(l3));
  EXPECT_LT(d1, 0.75 * d0);
  EXPECT_LT(d2, 0.75 * d1);
  EXPECT_LT(d3, 0.75 * d2);
  EXPECT_LT(radius_spread(l3), 0.02);
  EXPECT_NEAR(max_normal_jump_deg(subdivide(ico, 2, SubdivisionScheme::midpoint)), d0, 1e-9);
}
