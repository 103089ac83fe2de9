// Failing quantize attempts fail fast (issue 5, goal 2): the repair untangler after rounding runs only
// the small rings of the folds by default; on the close-cones box this must not change the outcome
// compared with the full ring 2 / 4 / 8 + global schedule. Collinear acceptance (goal 3) never needs
// more scale steps than the strict check.
#include <gtest/gtest.h>

#include <chrono>

#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

QuantizeOptions close_cone_options() {
  QuantizeOptions o;
  o.target_faces = 10;
  o.max_scale_steps = 12;
  o.local_repair = false;  // these tests need failing first scales; the local repair makes this box valid at
                           // the first scale (test_local_repair.cpp)
  o.cone_offset_max_distance = 0.0;  // ... and so does the cone offset retry (test_cone_offsets.cpp)
  return o;
}

TEST(QuantizeFailFast, SmallRepairRingsGiveTheSameResultAsTheFullSchedule) {
  const SeamlessMap m = testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 0.05), 1.0);
  QuantizeOptions fast = close_cone_options();
  QuantizeOptions full = close_cone_options();
  full.repair_untangle_max_ring = 8;
  full.repair_untangle_global = true;
  ASSERT_EQ(fast.repair_untangle_max_ring, 4);
  ASSERT_FALSE(fast.repair_untangle_global);
  const QuantizeResult rf = quantize_seamless_map(m, fast);
  const QuantizeResult rl = quantize_seamless_map(m, full);
  ASSERT_TRUE(rf.validity.valid) << rf.validity.summary();
  ASSERT_TRUE(rl.validity.valid) << rl.validity.summary();
  EXPECT_GT(rf.report.scale_steps, 0);  // the first scale really fails here
  EXPECT_EQ(rf.report.scale_steps, rl.report.scale_steps);
  EXPECT_EQ(rf.report.expected_quads, rl.report.expected_quads);
  EXPECT_EQ(rf.report.attempts.size(), rl.report.attempts.size());
  for (size_t i = 0; i + 1 < rf.report.attempts.size(); ++i) EXPECT_FALSE(rf.report.attempts[i].valid) << i;
}

TEST(QuantizeFailFast, CollinearAcceptanceNeverNeedsMoreSteps) {
  const SeamlessMap m = testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 0.05), 1.0);
  QuantizeOptions strict = close_cone_options();
  strict.accept_collinear_faces = false;
  const QuantizeOptions lenient = close_cone_options();
  ASSERT_TRUE(lenient.accept_collinear_faces);
  const QuantizeResult rs = quantize_seamless_map(m, strict);
  const QuantizeResult rl = quantize_seamless_map(m, lenient);
  ASSERT_TRUE(rs.validity.valid) << rs.validity.summary();
  ASSERT_TRUE(rl.validity.valid) << rl.validity.summary();
  EXPECT_EQ(rs.report.num_collinear_faces, 0);
  EXPECT_EQ(rs.validity.num_non_positive_faces, 0);
  EXPECT_LE(rl.report.scale_steps, rs.report.scale_steps);
  EXPECT_EQ(rl.validity.num_negative_faces, 0);
  EXPECT_EQ(rl.validity.num_coincident_faces, 0);
  EXPECT_EQ(rl.validity.num_non_positive_faces, rl.report.num_collinear_faces);
  EXPECT_TRUE(check_integer_grid_map(rl.igm, 1e-6, true).valid);
}

}  // namespace
}  // namespace rsp::quantize
