// Cusp angle on meshes remeshed for their slivers (FeaturesOptions::remesh_cusp_angle_deg, issue 8, abc5):
// a triangular prism with a 16.5-degree apex, tessellated as fans of slivers (a raw CAD export), is
// remeshed by the default rule; the 16.5-degree sectors of its end caps at the apex are cusps there
// (18 degrees), while the same sectors on a well-shaped, unremeshed prism stay (cusp_angle_deg = 15).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "tests/support/rsp_test_meshes.h"
#include "core/error.h"
#include "core/mesh.h"
#include "stages/features/feature_remesh.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

constexpr double kApexDeg = 16.5;

// Prism over the triangle A = (0, 0), B, C = (1, -+tan(apex / 2)) in z = [0, 2]. Every face is the fan of
// its boundary points (m segments per side) around a point at fraction `fan` from its first corner
// towards its centroid (small fan: slivers; 1: the centroid, well shaped).
core::Mesh fan_prism(int m, double fan) {
  const double t = std::tan(0.5 * kApexDeg * M_PI / 180.0);
  const core::Vec3 A(0, 0, 0), B(1, -t, 0), C(1, t, 0), Z(0, 0, 2);
  const std::vector<std::vector<core::Vec3>> faces = {
      {A, C, B}, {A + Z, B + Z, C + Z}, {A, B, B + Z, A + Z}, {B, C, C + Z, B + Z}, {C, A, A + Z, C + Z}};
  rsp::test::VertexPool pool;  // vertices welded at 1e-9
  std::vector<core::Vec3>& pos = pool.x;
  auto vertex = [&](const core::Vec3& p) { return pool.id(p); };
  std::vector<std::array<int, 3>> tris;
  for (const auto& f : faces) {
    std::vector<int> ring;
    core::Vec3 centroid = core::Vec3::Zero();
    for (size_t s = 0; s < f.size(); ++s) {
      centroid += f[s] / double(f.size());
      for (int k = 0; k < m; ++k) ring.push_back(vertex(f[s] + (f[(s + 1) % f.size()] - f[s]) * (double(k) / m)));
    }
    const int c = vertex(f[0] + fan * (centroid - f[0]));
    for (size_t i = 0; i < ring.size(); ++i) tris.push_back({c, ring[i], ring[(i + 1) % ring.size()]});
  }
  core::Mesh mesh;
  mesh.vertices.resize(int(pos.size()), 3);
  for (int v = 0; v < int(pos.size()); ++v) mesh.vertices.row(v) = pos[v].transpose();
  mesh.triangles.resize(int(tris.size()), 3);
  for (int i = 0; i < int(tris.size()); ++i)
    for (int k = 0; k < 3; ++k) mesh.triangles(i, k) = tris[i][k];
  return mesh;
}

TEST(FeaturesRemeshCusps, RemeshedSliverPrismDropsItsSixteenDegreeApexCusps) {
  const core::Mesh prism = fan_prism(24, 0.05);
  ASSERT_GT(sliver_fraction(prism, 5.0), 0.5);
  FeaturesOptions o;  // defaults: remesh = auto (slivers), cusp_angle_deg 15, remesh_cusp_angle_deg 18
  o.remesh_faces = 3000;
  FeaturesReport r;
  detect_features(prism, o, &r);
  ASSERT_TRUE(r.remeshed);
  EXPECT_EQ(r.remesh_trigger, "slivers");
  // One cap edge (at least) is unflagged at each of the two apex cusps.
  EXPECT_GE(r.num_cusp_edges_dropped, 2);
  // The cusp angle of the input mesh alone (15) keeps both 16.5-degree sectors.
  FeaturesOptions plain = o;
  plain.remesh_cusp_angle_deg = 0.0;
  FeaturesReport rp;
  detect_features(prism, plain, &rp);
  ASSERT_TRUE(rp.remeshed);
  EXPECT_EQ(rp.num_cusp_edges_dropped, 0);
  EXPECT_LT(r.num_constrained_edges, rp.num_constrained_edges);
  // cusp_angle_deg = 0 disables cusps on remeshed meshes too.
  FeaturesOptions none = o;
  none.cusp_angle_deg = 0.0;
  FeaturesReport rn;
  detect_features(prism, none, &rn);
  EXPECT_EQ(rn.num_cusp_edges_dropped, 0);
}

TEST(FeaturesRemeshCusps, WellShapedPrismKeepsItsApexSectors) {
  const core::Mesh prism = fan_prism(6, 1.0);  // centroid fans (the caps' fans still have slivers)
  FeaturesOptions o;
  o.remesh = FeaturesRemesh::off;  // the input mesh: cusp_angle_deg = 15 alone
  FeaturesReport r;
  detect_features(prism, o, &r);
  EXPECT_FALSE(r.remeshed);
  EXPECT_EQ(r.num_cusp_edges_dropped, 0);  // 16.5 > cusp_angle_deg = 15
  o.cusp_angle_deg = 17.0;                 // ... and they are cusps above 16.5
  detect_features(prism, o, &r);
  EXPECT_GE(r.num_cusp_edges_dropped, 2);
  FeaturesOptions bad;
  bad.remesh_cusp_angle_deg = 90.0;
  EXPECT_THROW(detect_features(prism, bad), core::Error);
}

}  // namespace
}  // namespace rsp::stages
