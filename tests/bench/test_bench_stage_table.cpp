// rsp-bench stages (issue 8's per-stage table) on a synthetic run directory: an ok run, a run that
// failed in rsp (its report holds the stages before), a run killed in rsp (report "running").
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "benchmarks/batch/stage_table.h"
#include "core/error.h"
#include "tests/cli/cli_fixture.h"

namespace rsp::pipeline::bench {
namespace {
namespace fs = std::filesystem;

class StageTable : public testing::CliScratchTest {
 protected:
  void model(const std::string& name, const Json& row, const Json& report) {
    const fs::path d = fs::path(at("run")) / "models" / name / "rsp-remesh";
    fs::create_directories(d);
    std::ofstream(d / "row.json") << row.dump();
    if (!report.is_null()) std::ofstream(d / "out.report.json") << report.dump();
  }
  static Json early_stages() {
    return Json::array(
        {{{"stage", "load"}, {"seconds", 0.25}, {"summary", {{"faces", 100}}}},
         {{"stage", "features"},
          {"seconds", 0.5},
          {"summary", {{"sharp_edges_kept", 40}, {"sharp_edges_dropped", 7}, {"cusp_edges_dropped", 3},
                       {"curves", 5}, {"dropped_curves", 2}}}},
         {{"stage", "frame_field"},
          {"seconds", 0.125},
          {"summary", {{"cones", Json::array({{{"index", -0.25}}, {{"index", 0.25}}, {{"index", 0.25}}})}}}}});
  }
};

TEST_F(StageTable, ReadsOkFailedAndKilledRunsIntoOneTable) {
  Json ok_stages = early_stages();
  ok_stages.push_back({{"stage", "rsp"},
                       {"seconds", 1.5},
                       {"failed_attempt_seconds", 0.5},  // a retry's first attempt counts in the stage's time
                       {"summary", {{"iterations", 9}, {"max_residual", 3.5e-13}, {"merit_steps", 2}}}});
  ok_stages.push_back({{"stage", "integrate"},
                       {"seconds", 1.0},
                       {"summary", {{"flips_before_reweighting", 4}, {"flipped_triangles", 1}}}});
  ok_stages.push_back({{"stage", "quantize"},
                       {"seconds", 3.0},
                       {"summary", {{"flips_before", 1}, {"flips_after_untangle", 0}, {"expected_quads", 4100},
                                    {"target_quads", 4000.0}, {"scale_steps", 1}}}});
  ok_stages.push_back({{"stage", "extract"}, {"seconds", 0.5}, {"summary", {{"metrics", {{"num_faces", 4100}}}}}});
  model("alpha", {{"status", "ok"}, {"wall_seconds", 99.0}}, {{"status", "ok"}, {"stages", ok_stages}});
  model("beta", {{"status", "failed"}, {"stage", "rsp"}, {"message", "rsp: no convergence after 200 iterations"}},
        {{"status", "failed"}, {"stage", "rsp"}, {"stages", early_stages()}});
  model("gamma", {{"status", "timeout"}, {"wall_seconds", 300.0}, {"message", "time limit 300 s exceeded"}},
        {{"status", "running"}, {"last_stage", "frame_field"}, {"stages", early_stages()}});
  model("delta", {{"status", "crashed"}}, Json());

  const auto rows = read_stage_table(at("run"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].model, "alpha");  // sorted by name
  EXPECT_EQ(rows[1].model, "beta");
  EXPECT_EQ(rows[3].model, "gamma");
  EXPECT_EQ(rows[3].stage, "rsp");  // killed while rsp ran: the stage after the last finished one
  EXPECT_EQ(rows[1].stage_seconds.size(), 3u);
  EXPECT_EQ(rows[2].stage_seconds.size(), 0u);

  const std::string md = stage_table_markdown(rows);
  // ok row: features 40 / 7 (3 cusp), 5 curves (2 dropped), 3 cones (1-/2+), 9 its, merit, flips, quads.
  EXPECT_NE(md.find("| alpha | ok | 40 / 7 (3 cusp) | 5 (2) | 3 (1-/2+) | 9 | 3.5e-13 | merit (2 steps) | 4 -> 1 | "
                    "1 -> 0 | 4100 (4000) | 1 | 0.25 | 0.50 | 0.12 | 2.00 | | 1.00 | 3.00 | 0.50 | 7.4 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| beta | failed (rsp) | 40 / 7 (3 cusp) | 5 (2) | 3 (1-/2+) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| gamma | timeout (rsp) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| delta | crashed |  |  |  |  |  |  |"), std::string::npos) << md;  // nothing known
  EXPECT_NE(md.find("1 of 4 models ok"), std::string::npos) << md;
  EXPECT_NE(md.find("- beta: failed (rsp): rsp: no convergence after 200 iterations"), std::string::npos) << md;
  EXPECT_NE(md.find("- gamma: timeout (rsp): time limit 300 s exceeded"), std::string::npos) << md;
}

TEST_F(StageTable, MissingRunDirectoryIsAMissingInputError) {
  try {
    read_stage_table(at("nothing"));
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::missing_input);
    EXPECT_NE(std::string(e.what()).find("not a directory"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::pipeline::bench
