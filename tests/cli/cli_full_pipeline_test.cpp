// rsp-remesh end to end on a small generated closed mesh: exit status, a pure quad output file, the
// metrics.json beside it, the report, the stage lines, and a failing stage (exit 1 + failure report).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "tests/cli/cli_fixture.h"

namespace {
namespace fs = std::filesystem;
using rsp::testing::CliRun;
using rsp::testing::quote;
using rsp::testing::slurp;
using Json = nlohmann::json;

class CliFullPipelineTest : public rsp::testing::CliScratchTest {
 protected:
  void SetUp() override {
    CliScratchTest::SetUp();
    // A closed cube (side 2, 4 segments per edge) and a sphere, written by the test.
    rsp::core::write_obj(at("cube.obj"), rsp::core::make_cube(4));
    rsp::core::write_obj(at("sphere.obj"), rsp::core::make_icosphere(2));
  }
};

// Counts of an OBJ: faces by vertex count.
struct FaceCensus {
  int faces = 0, quads = 0, vertices = 0;
};
FaceCensus census(const std::string& path) {
  FaceCensus c;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag, tok;
    ls >> tag;
    if (tag == "v") ++c.vertices;
    if (tag != "f") continue;
    int n = 0;
    while (ls >> tok) ++n;
    ++c.faces;
    c.quads += n == 4;
  }
  return c;
}

TEST_F(CliFullPipelineTest, CubeRunsEveryStageToAPureQuadMesh) {
  std::ofstream(at("c.json")) << R"({"version": 1, "input": "cube.obj", "output": "out/cube_quads.obj",
    "target": {"faces": 96}, "cache": {"dir": "cache"}})";
  CliRun r = rsp("c.json");
  ASSERT_EQ(r.status, 0) << r.err;
  // One line per stage, in order, each with its summary.
  std::size_t last = 0;
  for (const char* stage : {"load", "features", "frame_field", "rsp", "cut", "integrate", "quantize", "extract"}) {
    std::smatch m;
    std::regex line(std::string("\\n") + stage + " +[0-9.]+ s  \\(computed\\)  [^\\n]+");
    ASSERT_TRUE(std::regex_search(r.err, m, line)) << stage << "\n" << r.err;
    EXPECT_GT(std::size_t(m.position(0)), last) << stage;
    last = m.position(0);
  }
  EXPECT_NE(r.err.find("rsp "), std::string::npos);
  EXPECT_TRUE(std::regex_search(r.err, std::regex("converged in [0-9]+ Newton iteration"))) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("extract .*96 quads \\(target 96\\), quad fraction 1"))) << r.err;
  const std::string out = at("out/cube_quads.obj");
  EXPECT_NE(r.err.find("output    written to " + out + " (mesh of stage extract)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("metrics   " + at("out/cube_quads.metrics.json")), std::string::npos) << r.err;

  // Pure quads: 4 x 4 per face of the cube of side 2 (target 96 quads).
  const FaceCensus c = census(out);
  EXPECT_EQ(c.faces, 96);
  EXPECT_EQ(c.quads, c.faces);
  EXPECT_EQ(c.vertices - 2 * c.faces + c.faces, 2);  // closed quad mesh: E = 2F, chi = V - E + F
  const Json m = Json::parse(slurp(at("out/cube_quads.metrics.json")));
  EXPECT_EQ(m["num_faces"], 96);
  EXPECT_EQ(m["target_faces"], 96);
  EXPECT_DOUBLE_EQ(m["quad_fraction"].get<double>(), 1.0);
  EXPECT_EQ(m["euler_input"], 2);
  EXPECT_EQ(m["euler_output"], 2);
  EXPECT_EQ(m["boundary_loops_input"], 0);
  EXPECT_EQ(m["boundary_loops_output"], 0);
  EXPECT_LT(m["angle_deviation_deg"]["max"].get<double>(), 1e-6);
  EXPECT_NEAR(m["feature_coverage"].get<double>(), 1.0, 1e-9);  // 1 + round-off

  const Json rep = Json::parse(slurp(at("out/cube_quads.report.json")));
  EXPECT_EQ(rep["status"], "ok");
  EXPECT_EQ(rep["output_stage"], "extract");
  EXPECT_EQ(rep["metrics"], at("out/cube_quads.metrics.json"));
  ASSERT_EQ(rep["stages"].size(), 8u);
  EXPECT_EQ(rep["stages"][3]["stage"], "rsp");
  EXPECT_EQ(rep["stages"][3]["summary"]["converged"], true);
  EXPECT_EQ(rep["stages"][7]["summary"]["quads"], 96);
  EXPECT_EQ(rep["stages"][7]["summary"]["metrics"], m);

  // Again: everything cached, the same bytes; a new target re-runs quantize and extract only.
  const std::string first = slurp(out);
  CliRun again = rsp("c.json");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(again.err.find("(computed)"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(out), first);
  CliRun target = rsp("c.json --set target.faces=24");
  ASSERT_EQ(target.status, 0) << target.err;
  std::string computed;
  const std::regex computed_line("\\n([a-z_]+) +[0-9.]+ s  \\(computed\\)");
  for (auto it = std::sregex_iterator(target.err.begin(), target.err.end(), computed_line); it != std::sregex_iterator();
       ++it)
    computed += (*it)[1].str() + " ";
  EXPECT_EQ(computed, "quantize extract ");
  EXPECT_EQ(census(out).faces, 24);  // 2 x 2 per face
}

TEST_F(CliFullPipelineTest, FailingStageExits1WithAFailureReport) {
  CliRun r = rsp("--input sphere.obj --output s.obj --no-cache --set stages.rsp.max_iterations=1");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("error: stage rsp failed: rsp: no convergence after 1 Newton iterations"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("max|G| = "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(at("s.obj")));
  const Json rep = Json::parse(slurp(at("s.report.json")));
  EXPECT_EQ(rep["status"], "failed");
  EXPECT_EQ(rep["stage"], "rsp");
  EXPECT_EQ(rep["exit_code"], 1);
  EXPECT_NE(rep["message"].get<std::string>().find("max|G| = "), std::string::npos);
  // The stages that finished before rsp are in the report, with their summaries (what a failed
  // batch row is diagnosed from: features kept, cones).
  ASSERT_EQ(rep["stages"].size(), 3u) << rep.dump(2);
  EXPECT_EQ(rep["stages"][0]["stage"], "load");
  EXPECT_EQ(rep["stages"][2]["stage"], "frame_field");
  EXPECT_TRUE(rep["stages"][2]["summary"].contains("num_cones")) << rep.dump(2);
  // rsp.retry_with_sliver_flips ran features again with the flips; the retry's records replace the
  // first attempt's, and the message names both attempts.
  EXPECT_NE(rep["stages"][1].value("note", std::string()).find("refine_flip_slivers = true"), std::string::npos)
      << rep.dump(2);
  EXPECT_NE(rep["message"].get<std::string>().find("after a retry with features.refine_flip_slivers"),
            std::string::npos);
  // The first attempt's features time is kept beside the retry's.
  EXPECT_GT(rep["stages"][1].value("failed_attempt_seconds", 0.0), 0.0) << rep.dump(2);
  EXPECT_FALSE(rep["stages"][0].contains("failed_attempt_seconds"));  // load ran once
}

TEST_F(CliFullPipelineTest, UntilRunWritesAnOkReportOfTheStagesItRan) {
  CliRun r = rsp("--input sphere.obj --output s.obj --no-cache --until features");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(at("s.obj")));
  const Json rep = Json::parse(slurp(at("s.report.json")));
  EXPECT_EQ(rep["status"], "ok");
  EXPECT_EQ(rep["last_stage"], "features");
  ASSERT_EQ(rep["stages"].size(), 2u);
  EXPECT_FALSE(rep.contains("output"));
}

}  // namespace
