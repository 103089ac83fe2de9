// Feature-preserving remeshing of sliver inputs (features.remesh, stages/features/feature_remesh.h,
// issue 8). A box whose faces are fans of slivers (the shape of a raw CAD tessellation) is remeshed
// by the default (auto) rule; the box's corners, creases, area and topology must survive exactly,
// the slivers must not, and a well-shaped mesh must be left alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "tests/support/rsp_test_meshes.h"
#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "stages/features/feature_remesh.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

const core::Vec3 kSize(2.0, 1.0, 0.5);

// Box [0, 2] x [0, 1] x [0, 0.5]; every box edge has m segments; each face is the fan of its 4m boundary
// points around an interior point at (fan_s, fan_t) of the face (near a corner: slivers).
core::Mesh sliver_box(int m, double fan_s, double fan_t) {
  const core::Vec3 X(kSize.x(), 0, 0), Y(0, kSize.y(), 0), Z(0, 0, kSize.z());
  const std::array<std::array<core::Vec3, 3>, 6> faces = {{{core::Vec3::Zero(), Y, X},
                                                           {Z, X, Y},
                                                           {core::Vec3::Zero(), X, Z},
                                                           {Y, Z, X},
                                                           {core::Vec3::Zero(), Z, Y},
                                                           {X, Y, Z}}};  // origin, A, B with A x B outward
  rsp::test::VertexPool pool;  // vertices welded at 1e-9
  std::vector<core::Vec3>& pos = pool.x;
  auto vertex = [&](const core::Vec3& p) { return pool.id(p); };
  std::vector<std::array<int, 3>> tris;
  for (const auto& f : faces) {
    std::vector<int> ring;
    for (int side = 0; side < 4; ++side)
      for (int k = 0; k < m; ++k) {
        const double r = double(k) / m;
        const double s = side == 0 ? r : side == 1 ? 1.0 : side == 2 ? 1.0 - r : 0.0;
        const double t = side == 0 ? 0.0 : side == 1 ? r : side == 2 ? 1.0 : 1.0 - r;
        ring.push_back(vertex(f[0] + s * f[1] + t * f[2]));
      }
    const int c = vertex(f[0] + fan_s * f[1] + fan_t * f[2]);
    for (int i = 0; i < int(ring.size()); ++i) tris.push_back({c, ring[i], ring[(i + 1) % ring.size()]});
  }
  core::Mesh mesh;
  mesh.vertices.resize(int(pos.size()), 3);
  for (int v = 0; v < int(pos.size()); ++v) mesh.vertices.row(v) = pos[v].transpose();
  mesh.triangles.resize(int(tris.size()), 3);
  for (int t = 0; t < int(tris.size()); ++t)
    for (int k = 0; k < 3; ++k) mesh.triangles(t, k) = tris[t][k];
  return mesh;
}

double area(const core::Mesh& m) {
  double a = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const core::Vec3 p = m.vertices.row(m.triangles(f, 0)).transpose(), q = m.vertices.row(m.triangles(f, 1)).transpose(),
                     r = m.vertices.row(m.triangles(f, 2)).transpose();
    a += 0.5 * (q - p).cross(r - p).norm();
  }
  return a;
}

// Number of box extremes (0 or size) among the coordinates of p, to 1e-12.
int extreme_coordinates(const core::Vec3& p) {
  int n = 0;
  for (int k = 0; k < 3; ++k) n += std::abs(p[k]) < 1e-12 || std::abs(p[k] - kSize[k]) < 1e-12;
  return n;
}

TEST(FeaturesRemesh, SliverBoxIsRemeshedKeepingCornersCreasesAndArea) {
  const core::Mesh box = sliver_box(30, 0.02, 0.03);
  const double slivers_in = sliver_fraction(box, 5.0);
  EXPECT_GT(slivers_in, 0.9);
  FeaturesOptions o;  // remesh = auto
  o.remesh_faces = 3000;
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(box, o, &rep);
  std::printf("  sliver box: %d faces, %.1f%% slivers -> remeshed %d faces (%.2f%% slivers), %d curves, %d corners, "
              "max distance %.2e\n", box.num_faces(), 100 * slivers_in, fm.mesh.num_faces(),
              100 * sliver_fraction(fm.mesh, 5.0), fm.num_curves, int(fm.feature_corners.size()), rep.remesh_max_distance);
  ASSERT_TRUE(rep.remeshed);
  EXPECT_DOUBLE_EQ(rep.sliver_fraction, slivers_in);
  EXPECT_EQ(rep.num_sharp_edges, 12 * 30);  // detection counts are the input's
  EXPECT_LT(sliver_fraction(fm.mesh, 5.0), 0.01);
  EXPECT_GT(fm.mesh.num_faces(), 1500);
  EXPECT_LT(fm.mesh.num_faces(), 6000);
  EXPECT_EQ(fm.num_input_vertices, 0);
  // Topology, area and distance: the box is planar-faced, so the projection is exact up to round-off.
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  EXPECT_EQ(fm.mesh.num_vertices() - topo.num_edges() + fm.mesh.num_faces(), 2);
  EXPECT_NEAR(area(fm.mesh), 2 * (2.0 * 1.0 + 2.0 * 0.5 + 1.0 * 0.5), 1e-9);
  EXPECT_LT(rep.remesh_max_distance, 1e-9);
  // The 8 box corners are vertices (never moved), and the only feature corners.
  EXPECT_EQ(fm.num_curves, 12);
  ASSERT_EQ(int(fm.feature_corners.size()), 8);
  for (int v : fm.feature_corners) EXPECT_EQ(extreme_coordinates(fm.mesh.vertices.row(v).transpose()), 3) << v;
  // Every constrained edge lies on a box edge, and together they cover the 12 edges (total length 14).
  double length = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (!fm.edge_constrained[e]) continue;
    const int h = topo.edge_h0(e);
    const core::Vec3 a = fm.mesh.vertices.row(topo.from(h)).transpose(), b = fm.mesh.vertices.row(topo.to(h)).transpose();
    EXPECT_GE(extreme_coordinates(a), 2);
    EXPECT_GE(extreme_coordinates(b), 2);
    EXPECT_GE(extreme_coordinates(0.5 * (a + b)), 2);
    length += (a - b).norm();
  }
  EXPECT_NEAR(length, 4 * (kSize.x() + kSize.y() + kSize.z()), 1e-9);
  // No constrained edge is sharp-free: every interior edge off the box edges is flat.
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h = topo.edge_h0(e);
    const core::Vec3 mid = 0.5 * (fm.mesh.vertices.row(topo.from(h)) + fm.mesh.vertices.row(topo.to(h))).transpose();
    EXPECT_EQ(bool(fm.edge_constrained[e]), extreme_coordinates(mid) >= 2) << "edge " << e;
  }
}

// A curved boundary: an open cylinder of full-height slivers (corners 0.9 deg) around a 400-gon. CGAL
// relaxes boundary vertices along the remeshed polyline (they drifted 1.3% of the radius inside the
// polygon before the projection back onto the input curves); every boundary vertex must lie on the
// input's boundary polygon, and the remeshed surface within a chord sagitta of the input.
TEST(FeaturesRemesh, CurvedBoundaryVerticesStayOnTheInputPolygon) {
  const int n = 400;
  const core::Mesh cylinder = core::make_open_cylinder(n, 2);
  FeaturesOptions o;
  o.remesh_faces = 2000;
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(cylinder, o, &rep);
  ASSERT_TRUE(rep.remeshed);
  EXPECT_EQ(rep.remesh_vertices_off_curves, 0);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  EXPECT_EQ(topo.euler_characteristic(), 0);
  EXPECT_EQ(topo.num_boundary_loops(), 2);
  // Distance of a point at height z = 0 or 2 to the 400-gon of radius 1 in its plane.
  auto distance_to_polygon = [&](const core::Vec3& p) {
    double best = 1e300;
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
      const core::Vec3 a(std::cos(a0), std::sin(a0), p.z()), b(std::cos(a1), std::sin(a1), p.z());
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (a + t * (b - a) - p).norm());
    }
    return best;
  };
  int boundary = 0;
  double worst = 0, min_radius = 2;
  for (int v = 0; v < fm.mesh.num_vertices(); ++v) {
    const core::Vec3 p = fm.mesh.vertices.row(v).transpose();
    min_radius = std::min(min_radius, std::hypot(p.x(), p.y()));
    if (!topo.is_boundary_vertex(v)) continue;
    ++boundary;
    EXPECT_TRUE(std::abs(p.z()) < 1e-12 || std::abs(p.z() - 2.0) < 1e-12) << "vertex " << v;
    worst = std::max(worst, distance_to_polygon(p));
  }
  std::printf("  sliver cylinder: %d -> %d faces, %d boundary vertices, max distance to the polygon %.2e, min radius %.6f\n",
              cylinder.num_faces(), fm.mesh.num_faces(), boundary, worst, min_radius);
  EXPECT_GT(boundary, 60);  // edges of about 0.12 on two loops of length 2 pi
  EXPECT_LT(worst, 1e-12);
  // Interior vertices are CGAL-projected onto the input too: nothing lies inside the polygon's inradius.
  EXPECT_GT(min_radius, std::cos(M_PI / n) - 1e-9);
  EXPECT_LT(rep.remesh_max_distance, 1e-3);  // chord sagitta of ~0.12-long edges on radius 1, over diagonal 3.46
}

TEST(FeaturesRemesh, WellShapedMeshIsLeftAloneByAuto) {
  const core::Mesh box = sliver_box(4, 0.5, 0.5);  // centred fans: smallest corner 18 deg
  EXPECT_EQ(sliver_fraction(box, 5.0), 0.0);
  FeaturesOptions automatic, off;
  off.remesh = FeaturesRemesh::off;
  FeaturesReport ra, ro;
  const FeatureMesh a = detect_features(box, automatic, &ra), b = detect_features(box, off, &ro);
  EXPECT_FALSE(ra.remeshed);
  EXPECT_EQ(a.num_input_vertices, box.num_vertices());
  ASSERT_EQ(a.mesh.num_faces(), b.mesh.num_faces());
  EXPECT_TRUE(a.mesh.triangles == b.mesh.triangles);
  EXPECT_TRUE(a.mesh.vertices == b.mesh.vertices);
  EXPECT_TRUE(a.edge_constrained == b.edge_constrained);
  // on: remeshed although there are no slivers.
  FeaturesOptions on;
  on.remesh = FeaturesRemesh::on;
  on.remesh_faces = 1000;
  FeaturesReport rn;
  const FeatureMesh c = detect_features(box, on, &rn);
  EXPECT_TRUE(rn.remeshed);
  EXPECT_EQ(c.num_curves, 12);
  EXPECT_EQ(int(c.feature_corners.size()), 8);
}

TEST(FeaturesRemesh, OnWithUserEdgesIsAConfigErrorAndAutoSkips) {
  const core::Mesh box = sliver_box(30, 0.02, 0.03);
  FeaturesOptions on;
  on.remesh = FeaturesRemesh::on;
  on.user_feature_edges = {{box.triangles(0, 0), box.triangles(0, 1)}};
  try {
    detect_features(box, on);
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
    EXPECT_NE(std::string(e.what()).find("user feature edges"), std::string::npos) << e.what();
  }
  FeaturesOptions automatic = on;
  automatic.remesh = FeaturesRemesh::automatic;
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(box, automatic, &rep);
  EXPECT_FALSE(rep.remeshed);
  EXPECT_EQ(fm.num_input_vertices, box.num_vertices());
}

}  // namespace
}  // namespace rsp::stages
