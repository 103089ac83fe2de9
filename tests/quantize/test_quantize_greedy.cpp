// Greedy-rounding quantizer on synthetic seamless maps (issue 5 tests, QUANTIZE_EXTRACT.md 8.2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "quantize/quantize.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

QuantizeOptions with_scale(double s) {
  QuantizeOptions o;
  o.uv_scale = s;
  return o;
}

// Every coordinate of every corner of vertex v, for integrality checks.
bool vertex_is_integer(const IntegerGridMap& igm, int v) {
  for (int f = 0; f < igm.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      if (igm.mesh.triangles(f, c) == v) {
        const Eigen::Vector2d p = igm.corner_uv[3 * f + c];
        if (p.x() != std::round(p.x()) || p.y() != std::round(p.y())) return false;
      }
  return true;
}

TEST(QuantizeTarget, ScaleFromFacesAndEdgeLength) {
  const SeamlessMap m = testing::make_grid_seamless_map(4, 4, 1.0, 1.0, 2.0);  // uv area 4, 3D area 1
  QuantizeOptions o;
  o.target_faces = 100;
  double quads = 0;
  EXPECT_NEAR(uv_scale_for_target(m, o, &quads), 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(quads, 100.0);
  o.target_faces = 0;
  o.target_edge_length = 0.05;  // 400 quads of area 0.0025
  EXPECT_NEAR(uv_scale_for_target(m, o, &quads), 10.0, 1e-9);
  EXPECT_NEAR(quads, 400.0, 1e-9);
  o.target_edge_length = 0;
  try {
    uv_scale_for_target(m, o);
    FAIL() << "no target must be a config error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
  }
}

TEST(QuantizeGreedy, PlanarGridWithNonIntegerScale) {
  // [0,1.3] x [0,0.9] at scale 3.37: boundary iso-values 0, 4.381 and 0, 3.033 round to 4 x 3.
  const SeamlessMap m = testing::make_grid_seamless_map(8, 6, 1.3, 0.9, 1.0, 0, 0.3);
  const QuantizeResult r = quantize_seamless_map(m, with_scale(3.37));
  EXPECT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_EQ(r.report.expected_quads, 12);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_EQ(r.report.flips_after, 0);
  EXPECT_EQ(r.validity.num_non_positive_faces, 0);
}

TEST(QuantizeGreedy, PlanarGridWithRandomChartsAndScales) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const double scale = 2.0 + 0.731 * seed;
    const SeamlessMap m = testing::make_grid_seamless_map(7, 7, 1.0, 1.0, 1.0, seed, 0.25);
    const QuantizeResult r = quantize_seamless_map(m, with_scale(scale));
    ASSERT_TRUE(r.validity.valid) << "seed " << seed << ": " << r.validity.summary();
    // an integer rectangle whose sides are within one unit of the scaled sides
    const double lo = std::pow(std::max(1.0, scale - 1.0), 2), hi = std::pow(scale + 1.0, 2);
    EXPECT_GE(r.report.expected_quads, lo) << "seed " << seed;
    EXPECT_LE(r.report.expected_quads, hi) << "seed " << seed;
    EXPECT_EQ(r.report.num_cut_edges, 0);
  }
}

TEST(QuantizeGreedy, CubeWithOffIntegerCones) {
  // box face [-1,1]^2 at scale 1.73: every box side 3.46 becomes 3 or 4 (greedy order decides), so
  // the quad count is 2 (ab + bc + ca) with a, b, c in {3, 4}.
  const SeamlessMap m = testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 1), 1.73);
  const QuantizeResult r = quantize_seamless_map(m, with_scale(1.0));
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_EQ(r.report.num_cones, 8);
  std::vector<long long> allowed;
  for (int a = 3; a <= 4; ++a)
    for (int b = 3; b <= 4; ++b)
      for (int c = 3; c <= 4; ++c) allowed.push_back(2 * (a * b + b * c + c * a));
  EXPECT_NE(std::find(allowed.begin(), allowed.end(), r.report.expected_quads), allowed.end())
      << r.report.expected_quads;
  int integer_cones = 0;
  for (int v = 0; v < m.mesh.num_vertices(); ++v)
    if (m.vertex_index_quarters[v] != 0) integer_cones += vertex_is_integer(r.igm, v);
  EXPECT_EQ(integer_cones, 8);
  // the same with the parity guard on (every cone/feature rounding checked for forced half-integers)
  QuantizeOptions guarded = with_scale(1.0);
  guarded.parity_guard_max_class = 2;
  const QuantizeResult g = quantize_seamless_map(m, guarded);
  EXPECT_TRUE(g.validity.valid) << g.validity.summary();
  EXPECT_NE(std::find(allowed.begin(), allowed.end(), g.report.expected_quads), allowed.end());
}

TEST(QuantizeGreedy, CubeWithSharpFeaturesAndTargetFaces) {
  const SeamlessMap m = testing::make_box_seamless_map(4, Eigen::Vector3d(1, 1, 1), 1.0, true);
  QuantizeOptions o;
  o.target_faces = 96;  // 16 per box face: uv scale 2, the cones land on integers
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_EQ(r.report.expected_quads, 96);
  EXPECT_NEAR(r.report.final_scale, 2.0, 1e-12);
}

TEST(QuantizeGreedy, FlatTorusRoundsThePeriods) {
  // periods 2.3 * 1.9 = 4.37 and 1.6 * 1.9 = 3.04 round to 4 and 3
  const SeamlessMap m = testing::make_flat_torus_seamless_map(9, 7, 2.3, 1.6, 1.9);
  const QuantizeResult r = quantize_seamless_map(m, with_scale(1.0));
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_EQ(r.report.expected_quads, 12);
  EXPECT_GT(r.report.num_cut_edges, 0);
  EXPECT_EQ(r.report.num_cones, 0);
}

TEST(QuantizeGreedy, DiskWithFeatureCurveOnIntegerIsoLine) {
  // square disk at scale 5.3, feature at y = 0.5 -> 2.65: boundary 5 x 5, feature on an integer line
  const SeamlessMap m = testing::make_grid_seamless_map(6, 6, 1.0, 1.0, 5.3, 0, 0.0, 3);
  const QuantizeResult r = quantize_seamless_map(m, with_scale(1.0));
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_EQ(r.report.expected_quads, 25);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  int feature_edges = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (!m.edge_feature[e]) continue;
    ++feature_edges;
    const int h = topo.edge_h0(e);
    const Eigen::Vector2d a = r.igm.corner_uv[h], b = r.igm.corner_uv[core::HalfedgeMesh::next(h)];
    EXPECT_EQ(a.y(), b.y());
    EXPECT_EQ(a.y(), std::round(a.y()));
    EXPECT_GT(a.y(), 0.0);
    EXPECT_LT(a.y(), 5.0);
  }
  EXPECT_EQ(feature_edges, 6);
}

TEST(QuantizeGreedy, CloseConesGrowTheScaleOrFailCleanly) {
  // box 2 x 2 x 0.1: at ~10 quads the thin side rounds to 0 and the map degenerates.
  const SeamlessMap m = testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 0.05), 1.0);
  QuantizeOptions o;
  o.target_faces = 10;
  o.max_scale_steps = 12;
  o.local_repair = false;  // the scale growth itself; the local repair makes this case valid at the first
                           // scale (test_local_repair.cpp, LocalRepair.CoincidentConesAcross...)
  o.cone_offset_max_distance = 0.0;  // ... and so does the cone offset retry (test_cone_offsets.cpp)
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_GT(r.report.scale_steps, 0);
  EXPECT_FALSE(r.report.attempts.front().valid);
  EXPECT_TRUE(r.report.attempts.back().valid);
  EXPECT_NEAR(r.report.final_scale, r.report.initial_scale * std::pow(o.scale_growth, r.report.scale_steps), 1e-9);
  EXPECT_NEAR(o.scale_growth, std::pow(2.0, 0.25), 1e-15);  // quads x sqrt(2) per step
  EXPECT_GT(r.report.expected_quads, 10);
  // with too few steps allowed it must fail with a clear error, never return an invalid map
  o.max_scale_steps = 1;
  try {
    quantize_seamless_map(m, o);
    FAIL() << "expected a stage failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("no valid integer-grid map after 2 scales"), std::string::npos) << e.what();
  }
}

TEST(QuantizeGreedy, UnalignedBoundaryIsBadInput) {
  SeamlessMap m;
  m.mesh = core::make_disk(3);
  m.corner_uv.resize(3 * m.mesh.num_faces());
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      m.corner_uv[3 * f + c] = Eigen::Vector2d(m.mesh.vertices(m.mesh.triangles(f, c), 0),
                                               m.mesh.vertices(m.mesh.triangles(f, c), 1));
  m.edge_rotation = testing::infer_edge_rotations(m.mesh, m.corner_uv);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  m.edge_feature.assign(topo.num_edges(), 0);
  m.vertex_index_quarters.assign(m.mesh.num_vertices(), 0);
  try {
    quantize_seamless_map(m, with_scale(3.0));
    FAIL() << "expected bad input";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("not aligned"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::quantize
