// Local repair of a rounding (quantize/local_repair.h, issue 5): when the map solved with the rounded
// integers fixed has non-positive faces, the integer rows near them are moved jointly by +-1 / +-2 at
// the same scale instead of growing the global scale.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/halfedge.h"
#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

// Plain rounding must fail at the first scale (so the case needs a repair), checked with no growth.
void expect_plain_rounding_fails(const SeamlessMap& m, QuantizeOptions o) {
  o.local_repair = false;
  o.cone_offset_max_distance = 0.0;  // the cone offset retry separates the box's cones too (test_cone_offsets.cpp)
  o.max_scale_steps = 0;
  try {
    quantize_seamless_map(m, o);
    FAIL() << "plain rounding was expected to give an invalid map at the first scale";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("non-positive faces"), std::string::npos) << e.what();
  }
}

// Box 2 x 2 x 0.1 at ~10 quads (scale ~1.07): the thin side (0.11 units) rounds to 0, so the two
// cones at the ends of each short box edge land on one grid point and their faces collapse. Plain
// rounding needs 9 scale steps (240 quads); the repair moves one iso-value by one unit: the thin
// side becomes 1, the others round to 2, so 2 (2*2 + 2*1 + 2*1) = 16 quads, the smallest valid map.
TEST(LocalRepair, CoincidentConesAcrossAThinBoxSideAreSeparatedAtTheFirstScale) {
  const SeamlessMap m = testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 0.05), 1.0);
  QuantizeOptions o;
  o.target_faces = 10;
  expect_plain_rounding_fails(m, o);
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  const IgmValidity again = check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces);
  EXPECT_TRUE(again.valid) << again.summary();
  EXPECT_EQ(again.num_non_positive_faces, 0);
  EXPECT_EQ(again.num_non_integer_cones, 0);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_GT(r.report.num_local_repair_moves, 0);
  EXPECT_EQ(r.report.expected_quads, 16);
  EXPECT_EQ(again.expected_quads, 16);
  ASSERT_FALSE(r.report.attempts.empty());
  EXPECT_GT(r.report.attempts.front().num_non_positive_before_local_repair, 0);
}

// Two feature lines 0.3 units apart (uv y = 0.6 and 0.9 in the square [0, 3]^2): both round to y = 1
// (or the lower one onto the boundary y = 0) and the strip between them collapses. Plain rounding
// needs 2 scale steps; the repair puts the lines on y = 1 and y = 2 at the first scale (3 x 3 quads).
TEST(LocalRepair, ThinStripBetweenTwoFeatureLinesIsKeptAtTheFirstScale) {
  SeamlessMap m = testing::make_grid_seamless_map(10, 10, 10.0, 10.0, 0.3, 0, 0.0, 2);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  int second_line = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    if (std::abs(m.mesh.vertices(a, 1) - 3.0) < 1e-12 && std::abs(m.mesh.vertices(b, 1) - 3.0) < 1e-12)
      m.edge_feature[e] = 1, ++second_line;
  }
  ASSERT_EQ(second_line, 10);
  QuantizeOptions o;
  o.uv_scale = 1.0;
  expect_plain_rounding_fails(m, o);
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_TRUE(check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces).valid);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_GT(r.report.num_local_repair_moves, 0);
  EXPECT_EQ(r.report.expected_quads, 9);
  // iso-values of the two lines (and of the boundary rows y = 0, 10) in the result
  double y0 = -1e9, y2 = -1e9, y3 = -1e9, y10 = -1e9;
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const double y = m.mesh.vertices(m.mesh.triangles(f, c), 1), uv = r.igm.corner_uv[3 * f + c].y();
      if (std::abs(y) < 1e-12) y0 = uv;
      if (std::abs(y - 2.0) < 1e-12) y2 = uv;
      if (std::abs(y - 3.0) < 1e-12) y3 = uv;
      if (std::abs(y - 10.0) < 1e-12) y10 = uv;
    }
  EXPECT_EQ(y0, 0.0);
  EXPECT_EQ(y2, 1.0);
  EXPECT_EQ(y3, 2.0);
  EXPECT_EQ(y10, 3.0);
}

// The repair never runs on a map that is valid after plain rounding: same result with and without it.
TEST(LocalRepair, ValidRoundingIsLeftAlone) {
  const SeamlessMap m = testing::make_grid_seamless_map(7, 7, 1.0, 1.0, 1.0, 3, 0.25);
  QuantizeOptions o;
  o.uv_scale = 4.4;
  const QuantizeResult with = quantize_seamless_map(m, o);
  o.local_repair = false;
  const QuantizeResult without = quantize_seamless_map(m, o);
  ASSERT_TRUE(with.validity.valid);
  EXPECT_EQ(with.report.num_local_repair_moves, 0);
  EXPECT_EQ(with.report.expected_quads, without.report.expected_quads);
  EXPECT_EQ(with.igm.corner_uv, without.igm.corner_uv);
}

}  // namespace
}  // namespace rsp::quantize
