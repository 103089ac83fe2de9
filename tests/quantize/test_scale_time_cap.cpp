// quantize.max_seconds_per_scale (issue 5: stanford-bunny / armadillo at 4k ran up to 16 same-scale attempts
// into the batch time limit): once a scale's budget is spent no retry starts; the plain attempt of every
// scale still completes, so the stage ends in a growth step or in a clear failure, never in a hang.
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

// Two feature lines 0.3 units apart in a 10 x 10 grid at uv scale 1 (test_local_repair.cpp): the plain
// rounding of the first scale collapses the strip between them, its local repair retry is valid, and the
// plain rounding is valid two scale steps later.
SeamlessMap thin_strip() { return testing::make_thin_strip_seamless_map(); }

QuantizeOptions strip_options() {
  QuantizeOptions o;
  o.uv_scale = 1.0;
  o.max_scale_steps = 6;
  return o;
}

TEST(QuantizeScaleTimeCap, SpentScaleBudgetSkipsTheRetriesAndGrowsTheScale) {
  const SeamlessMap m = thin_strip();
  QuantizeOptions o = strip_options();
  const QuantizeResult without = quantize_seamless_map(m, o);  // no cap: the retry fixes the first scale
  ASSERT_TRUE(without.validity.valid);
  ASSERT_EQ(without.report.scale_steps, 0);

  o.max_seconds_per_scale = 1e-9;
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_TRUE(check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces).valid);
  EXPECT_GT(r.report.scale_steps, 0);
  ASSERT_EQ(static_cast<int>(r.report.attempts.size()), r.report.scale_steps + 1);
  for (int s = 0; s < r.report.scale_steps; ++s) {
    EXPECT_FALSE(r.report.attempts[s].valid);
    EXPECT_NE(r.report.attempts[s].outcome.find("quantize.max_seconds_per_scale"), std::string::npos)
        << r.report.attempts[s].outcome;
    EXPECT_GE(r.report.attempts[s].num_non_positive_faces, 1);  // the plain attempt ran to its end
  }
  EXPECT_TRUE(r.report.attempts.back().valid);
  EXPECT_NEAR(r.report.final_scale, r.report.initial_scale * std::pow(o.scale_growth, r.report.scale_steps), 1e-9);
  EXPECT_GT(r.report.expected_quads, without.report.expected_quads);
}

TEST(QuantizeScaleTimeCap, NoScaleLeftFailsWithTheCapInTheMessage) {
  QuantizeOptions o = strip_options();
  o.max_scale_steps = 0;
  o.max_seconds_per_scale = 1e-9;
  try {
    quantize_seamless_map(thin_strip(), o);
    FAIL() << "the only scale fails without its retries";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    const std::string what = e.what();
    EXPECT_NE(what.find("no valid integer-grid map after 1 scales"), std::string::npos) << what;
    EXPECT_NE(what.find("scale time budget exceeded (quantize.max_seconds_per_scale)"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace rsp::quantize
