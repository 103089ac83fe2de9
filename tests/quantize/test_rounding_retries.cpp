// Session-6 rounding rules of the quantize stage (issue 5): the time budget (max_seconds), the parity
// repair of the cut translations (parity_repair_translations) on a real MAMBO map (S5 at 4000 quads
// stopped on a translation forced to a half integer by the translations rounded before it).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "quantize/from_integrate.h"
#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/integrate/integrate.h"
#include "stages/rsp/rsp_solver.h"
#include "tests/quantize/seamless_map_of_mesh.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

// A budget that is spent before the first batch stops the stage with its own message (not "no valid
// map after N scales"); without a budget the same map is valid.
TEST(QuantizeTimeBudget, SpentBudgetFailsWithItsMessage) {
  const SeamlessMap m = testing::make_grid_seamless_map(6, 6, 1.0, 1.0, 1.0, 3, 0.2);
  QuantizeOptions o;
  o.uv_scale = 3.3;
  o.max_seconds = 1e-9;
  try {
    quantize_seamless_map(m, o);
    FAIL() << "a spent time budget must fail the stage";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    const std::string what = e.what();
    EXPECT_NE(what.find("time budget of 1e-09 s CPU (quantize.max_seconds) exceeded"), std::string::npos) << what;
  }
  o.max_seconds = 0.0;
  const QuantizeResult r = quantize_seamless_map(m, o);
  EXPECT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_TRUE(check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces).valid);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_GT(r.report.expected_quads, 0);
}

SeamlessMap mambo_seamless_map(const std::string& name) {
  return rsp::testing::seamless_map_of_mesh("benchmarks/gate/meshes/" + name);
}

// S5 at 4000 quads: with the cut translations rounded under the parity repair the first scale gives
// a valid map (session 5: a translation forced to 12.5 stopped rounding, 5635 quads after one step).
TEST(QuantizeMamboS5, TranslationParityRepairReachesTheTargetAtTheFirstScale) {
  const SeamlessMap m = mambo_seamless_map("S5.obj");
  QuantizeOptions o;
  o.target_faces = 4000;
  o.max_scale_steps = 0;
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  const IgmValidity again = check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces);
  EXPECT_TRUE(again.valid) << again.summary();
  EXPECT_EQ(again.num_non_integer_cones, 0);
  EXPECT_EQ(again.num_inexact_transitions, 0);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_EQ(r.report.num_cones, 68);
  EXPECT_NEAR(static_cast<double>(r.report.expected_quads), 4000.0, 0.15 * 4000.0);
  EXPECT_EQ(again.expected_quads, r.report.expected_quads);
}

}  // namespace
}  // namespace rsp::quantize
