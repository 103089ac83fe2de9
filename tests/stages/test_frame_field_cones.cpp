// frame_field `prescribed_cones` mode: trivial connections (Crane et al. 2010).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "tests/support/mesh_generators_frame.h"

namespace rsp::stages {
namespace {

FeatureMesh plain(const core::Mesh& m) {
  FeaturesOptions fo;
  fo.sharp_angle_deg = 180.0;
  return detect_features(m, fo);
}

FrameFieldOptions cones_options(std::vector<std::array<int, 2>> cones) {
  FrameFieldOptions o;
  o.mode = FrameFieldMode::prescribed_cones;
  o.align_to_features = false;
  o.cones = std::move(cones);
  return o;
}

// Vertex of `m` nearest to direction d.
int nearest_vertex(const core::Mesh& m, const core::Vec3& d) {
  int best = 0;
  double best_dot = -2;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double c = m.vertices.row(v).normalized().dot(d.normalized());
    if (c > best_dot) best_dot = c, best = v;
  }
  return best;
}

// The frame's cones (sorted) with their quarter indices equal exactly the prescribed ones.
void expect_exact_cones(const FrameField& ff, std::vector<std::array<int, 2>> cones) {
  std::sort(cones.begin(), cones.end());
  std::vector<std::array<int, 2>> got;
  for (int v : ff.cones) got.push_back({v, static_cast<int>(std::lround(4 * ff.vertex_index[v]))});
  for (int v : ff.cones) EXPECT_EQ(4 * ff.vertex_index[v], std::round(4 * ff.vertex_index[v]));
  EXPECT_EQ(got, cones);
}

TEST(FrameFieldCones, EightQuarterConesOnAnIcosphereAtCubeCorners) {
  const core::Mesh sphere = core::make_icosphere(3);
  std::vector<std::array<int, 2>> cones;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) cones.push_back({nearest_vertex(sphere, core::Vec3(sx, sy, sz)), 1});
  FrameFieldReport rep;
  const FrameField ff = compute_frame_field(plain(sphere), cones_options(cones), &rep);
  expect_exact_cones(ff, cones);
  EXPECT_NEAR(rep.index_sum, 2.0, 1e-9);
  EXPECT_EQ(rep.num_generator_rows, 0);
  EXPECT_LT(rep.max_connection_adjustment, M_PI / 4);
  // Measured max |x_e| = 0.19 rad.
  EXPECT_GT(rep.max_connection_adjustment, 0.01);
}

TEST(FrameFieldCones, FourHalfConesAndTwoPlusOneOnASphere) {
  const core::Mesh sphere = core::make_icosphere(3);
  // Tetrahedron directions: 4 x +1/2.
  const std::vector<core::Vec3> tet = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  std::vector<std::array<int, 2>> cones;
  for (const auto& d : tet) cones.push_back({nearest_vertex(sphere, d), 2});
  FrameFieldReport rep;
  const FrameField ff = compute_frame_field(plain(sphere), cones_options(cones), &rep);
  expect_exact_cones(ff, cones);
  EXPECT_EQ(rep.num_odd_cones, 0);  // index 1/2: even
  // Mixed signs: 10 x +1/4 and 2 x -1/4 (sum 2).
  std::vector<std::array<int, 2>> mixed;
  const core::Mesh m = core::make_icosphere(3);
  for (int i = 0; i < 12; ++i) mixed.push_back({i, i < 10 ? 1 : -1});  // the 12 icosahedron vertices
  const FrameField ffm = compute_frame_field(plain(m), cones_options(mixed));
  expect_exact_cones(ffm, mixed);
}

TEST(FrameFieldCones, TorusWithoutConesAndWithAPairIsConsistent) {
  const core::Mesh torus = core::make_torus(32, 16);
  FrameFieldReport rep;
  const FrameField none = compute_frame_field(plain(torus), cones_options({}), &rep);
  EXPECT_TRUE(none.cones.empty());
  EXPECT_EQ(rep.num_generator_rows, 2);
  EXPECT_NEAR(rep.index_sum, 0.0, 1e-9);
  // A +1/4, -1/4 pair on the outer equator.
  const FrameField pair = compute_frame_field(plain(torus), cones_options({{0, 1}, {16 * 8, -1}}), &rep);
  expect_exact_cones(pair, {{0, 1}, {16 * 8, -1}});
}

TEST(FrameFieldCones, DoubleTorusAndDiskWithBoundary) {
  const FeatureMesh dt = plain(testing::make_voxel_double_torus(3, 6));
  const core::HalfedgeMesh topo(dt.mesh.triangles, dt.mesh.num_vertices());
  ASSERT_EQ(topo.euler_characteristic(), -2);
  // 8 x -1/4 at the first interior vertices.
  std::vector<std::array<int, 2>> cones;
  for (int v = 0; v < topo.num_vertices() && cones.size() < 8; v += 37) cones.push_back({v, -1});
  FrameFieldReport rep;
  const FrameField ff = compute_frame_field(dt, cones_options(cones), &rep);
  EXPECT_EQ(rep.num_generator_rows, 4);
  expect_exact_cones(ff, cones);
  // Disk: boundary vertices are free, interior ones exact; sum of all indices = chi = 1.
  const FeatureMesh disk = plain(core::make_disk(8));
  const FrameField fd = compute_frame_field(disk, cones_options({{0, 1}}), &rep);
  expect_exact_cones(fd, {{0, 1}});
  EXPECT_NEAR(rep.index_sum, 1.0, 1e-9);
  EXPECT_EQ(rep.num_generator_rows, 0);
}

TEST(FrameFieldCones, RejectsPoincareHopfViolationsAndBadVertices) {
  const FeatureMesh sphere = plain(core::make_icosphere(2));
  auto expect_config_error = [&](const FeatureMesh& fm, const FrameFieldOptions& opt, const std::string& text) {
    try {
      compute_frame_field(fm, opt);
      ADD_FAILURE() << "expected an error containing '" << text << "'";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.code(), core::ErrorCode::bad_config) << e.what();
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  // 7 x +1/4 on a sphere: sum 7/4 != 2.
  std::vector<std::array<int, 2>> seven;
  for (int i = 0; i < 7; ++i) seven.push_back({i, 1});
  expect_config_error(sphere, cones_options(seven), "violate Poincare-Hopf: the indices sum to 7/4 = 1.75");
  expect_config_error(sphere, cones_options(seven), "must sum to 2");
  // No cones at all on a sphere.
  expect_config_error(sphere, cones_options({}), "sum to 0/4");
  expect_config_error(sphere, cones_options({{-1, 4}, {0, 4}}), "vertex -1 out of range");
  expect_config_error(sphere, cones_options({{3, 4}, {3, 4}}), "vertex 3 listed twice");
  const FeatureMesh disk = plain(core::make_disk(3));
  expect_config_error(disk, cones_options({{1 + 6 + 12, 1}}), "on the boundary");
  FrameFieldOptions aligned = cones_options({{0, 1}});
  aligned.align_to_features = true;
  expect_config_error(disk, aligned, "set frame_field.align_to_features = false");
}

TEST(FrameFieldCones, TooHighIndexOnACoarseRingIsReported) {
  // +1 at valence-5/6 vertices needs ~2 pi / 6 > pi/4 per ring edge: the matched field cannot show it.
  const FeatureMesh sphere = plain(core::make_icosphere(2));
  try {
    compute_frame_field(sphere, cones_options({{0, 4}, {3, 4}}));
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("prescribed cones not reproduced"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::stages
