// Cone separation with tied coordinates (issue 5, stanford-bunny 4k): two adjacent cones on one
// boundary loop share the loop's iso-value, so once their other coordinates round onto one integer
// every value of the shared one puts them onto one grid point. The separation check must see the
// pair as collapsed as soon as both coordinate differences are determined and zero.
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

// Rectangle 0.3 x 3 uv units (1 x 6 cells: the corner cones at each short side share an edge),
// shifted by (0.1, 0.45): the left / right sides round first (residues 0.1 / 0.4, both onto x = 0),
// the bottom / top ones (residue 0.45) later, when each cone pair is tied in y but not yet fixed.
// keep_feature_order is off: at rectangle corners its order pairs (the cones lie on lines of both
// axes) already keep x apart; on the bunny's boundary cones they did not, so the separation check
// has to hold on its own.
SeamlessMap shifted_thin_rectangle() {
  SeamlessMap m = testing::make_grid_seamless_map(1, 6, 0.3, 3.0, 1.0);
  for (auto& uv : m.corner_uv) uv += Eigen::Vector2d(0.1, 0.45);
  return m;
}

TEST(QuantizeTiedConeSeparation, ConesSharingABoundaryIsoValueAreSeparatedAtTheFirstScale) {
  const SeamlessMap m = shifted_thin_rectangle();
  QuantizeOptions o;
  o.uv_scale = 1.0;
  o.max_scale_steps = 0;
  o.keep_feature_order = false;
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  const IgmValidity again = check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces);
  EXPECT_TRUE(again.valid) << again.summary();
  EXPECT_EQ(again.num_non_positive_faces, 0);
  EXPECT_EQ(again.num_non_integer_cones, 0);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_EQ(r.report.num_cones, 4);
  // width 0.3 -> 1, height 3 -> 3: the smallest valid map
  EXPECT_EQ(r.report.expected_quads, 3);
  EXPECT_EQ(again.expected_quads, 3);
}

TEST(QuantizeTiedConeSeparation, WithoutTheTiedCheckTheFirstScaleEndsInAConflict) {
  const SeamlessMap m = shifted_thin_rectangle();
  QuantizeOptions o;
  o.uv_scale = 1.0;
  o.max_scale_steps = 0;
  o.keep_feature_order = false;
  o.cone_separation_tied = false;  // the check of sessions 3-7 (all four coordinates fixed)
  try {
    quantize_seamless_map(m, o);
    FAIL() << "expected no valid map at the first scale without the tied check";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("integer conflict"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::quantize
