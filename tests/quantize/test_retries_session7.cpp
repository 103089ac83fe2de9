// Same-scale retries of session 7 (issue 5) on real meshes: the parity-first retry (the integers of a
// parity conflict rounded before all others) and the cone-feature pinned retry (M2 at 1000 quads), and
// the near-cone retry (cone coordinates near the faces left non-positive on their other neighbouring
// integer, lion at 4000).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/error.h"
#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "tests/quantize/seamless_map_of_mesh.h"

namespace rsp::quantize {
namespace {

// The message of the stage failure, or "" when the map is valid.
std::string failure_of(const SeamlessMap& m, const QuantizeOptions& o) {
  try {
    quantize_seamless_map(m, o);
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    return e.what();
  }
  return "";
}

// M2 at 1000 quads: the first scale stopped on a parity conflict (cone coordinates 33 / 37 forced to
// half integers by the batches before them; session 6: one scale step, 1439 quads). Rounding the
// conflict's integers first gets past it (the first scale then ends in rounding with flipped faces,
// not in a conflict); with the pinned retry on top the first scale is valid (1097 quads).
TEST(QuantizeParityFirst, MamboM2At1000GetsPastTheConflictAtTheFirstScale) {
  const SeamlessMap m = rsp::testing::seamless_map_of_mesh("benchmarks/gate/meshes/M2.obj");
  QuantizeOptions o;
  o.target_faces = 1000;
  o.max_scale_steps = 0;
  o.parity_first_retries = 0;
  o.pin_cone_feature_offsets = false;
  o.cone_offset_max_distance = 0.0;  // the cone offset retry alone also makes this scale valid (session 9)
  const std::string before = failure_of(m, o);
  EXPECT_NE(before.find("integer conflict"), std::string::npos) << before;
  o.parity_first_retries = 3;
  const std::string after = failure_of(m, o);
  EXPECT_EQ(after.find("integer conflict"), std::string::npos) << after;
  EXPECT_NE(after.find("INVALID IGM"), std::string::npos) << after;
  o.pin_cone_feature_offsets = true;
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_TRUE(check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces).valid);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_EQ(r.report.num_cones, 40);
  EXPECT_NEAR(static_cast<double>(r.report.expected_quads), 1000.0, 0.15 * 1000.0);
}

// lion at 4000 quads: one face flipped at a -1/4 cone rounded 0.2-0.3 units (session 6: three scale
// steps, 11339 quads); the near-cone retry gives a valid map at the first scale.
TEST(QuantizeNearConeRetry, LionAt4000IsValidAtTheFirstScale) {
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/lion.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const SeamlessMap m = rsp::testing::seamless_map_of_mesh(
      std::filesystem::relative(path, RSP_SOURCE_DIR).string());
  QuantizeOptions o;
  o.target_faces = 4000;
  o.max_scale_steps = 0;
  o.retry_near_cone_max_faces = 0;
  o.pin_cone_feature_offsets = false;
  o.cone_offset_max_distance = 0.0;  // the cone offset retry alone also makes this scale valid (session 9)
  const std::string off = failure_of(m, o);
  EXPECT_NE(off.find("INVALID IGM"), std::string::npos) << off;
  o.retry_near_cone_max_faces = QuantizeOptions{}.retry_near_cone_max_faces;
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  const IgmValidity again = check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces);
  EXPECT_TRUE(again.valid) << again.summary();
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_EQ(r.report.num_cones, 52);
  EXPECT_NEAR(static_cast<double>(r.report.expected_quads), 4000.0, 0.15 * 4000.0);
  EXPECT_EQ(again.expected_quads, r.report.expected_quads);
}

}  // namespace
}  // namespace rsp::quantize
