// rsp-bench end to end with the real binaries: failure rows (missing file, bad mesh, time-limit kill)
// from rsp-remesh's report.json, a generic peer measured by our metrics code, the `metrics` tool,
// the summary files and exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "benchmarks/batch/metrics_tool.h"
#include "benchmarks/batch/row.h"
#include "benchmarks/batch/runner.h"
#include "benchmarks/batch/speed.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "tests/cli/cli_fixture.h"
#include "tests/support/bad_meshes.h"

namespace rsp::pipeline::bench {
namespace {
namespace fs = std::filesystem;

// Unit cube: 8 vertices, 6 outward quads; the input is the same cube cut along one diagonal each.
const char* kCubeQuads =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
const char* kCubeTriangles =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

class BenchRun : public testing::CliScratchTest {
 protected:
  testing::CliRun bench(const std::string& args) {
    const std::string cmd = "cd " + testing::quote(dir) + " && " + testing::quote(RSP_BENCH_BINARY) + " " + args +
                            " >" + testing::quote(at(".bout")) + " 2>" + testing::quote(at(".berr"));
    const int rc = std::system(cmd.c_str());
    testing::CliRun r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = testing::slurp(at(".bout"));
    r.err = testing::slurp(at(".berr"));
    return r;
  }
  BenchConfig config() {
    BenchConfig c;
    c.rsp_remesh = RSP_REMESH_BINARY;
    c.output_dir = at("out");
    c.cache = false;
    c.time_limit_seconds = 60;
    c.target_faces = 300;
    return c;
  }
};

TEST_F(BenchRun, MetricsToolMeasuresAPeerMeshWithOurCode) {
  std::ofstream(at("in.obj")) << kCubeTriangles;
  std::ofstream(at("q.obj")) << kCubeQuads;
  const Json m = metrics_for_files(at("in.obj"), at("q.obj"), 6);
  EXPECT_EQ(m["num_faces"], 6);
  EXPECT_DOUBLE_EQ(m["face_count_ratio"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(m["quad_fraction"].get<double>(), 1.0);
  EXPECT_EQ(m["interior_irregular"], 8);  // valence 3 at the corners
  EXPECT_EQ(m["non_quad_faces"], 0);
  EXPECT_NEAR(m["angle_deviation_deg"]["max"].get<double>(), 0.0, 1e-9);
  EXPECT_LT(m["hausdorff"].get<double>(), 1e-9);
  EXPECT_EQ(m["euler_output"], 2);

  // One quad split into two triangles: 7 faces, 5 quads; distances still cover the whole cube.
  std::string mixed = kCubeQuads;
  mixed.replace(mixed.find("f 1 4 3 2\n"), 10, "f 1 4 3\nf 1 3 2\n");
  std::ofstream(at("mixed.obj")) << mixed;
  const Json x = metrics_for_files(at("in.obj"), at("mixed.obj"), 6);
  EXPECT_EQ(x["num_faces"], 7);
  EXPECT_EQ(x["non_quad_faces"], 2);
  EXPECT_NEAR(x["quad_fraction"].get<double>(), 5.0 / 7.0, 1e-12);
  EXPECT_LT(x["hausdorff"].get<double>(), 1e-9);

  const auto r = bench("metrics in.obj q.obj --target 6 --out m.json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Json::parse(testing::slurp(at("m.json")))["num_faces"], 6);
}

TEST_F(BenchRun, AValidQuadMeshFarOffTheInputIsNotAValidRow) {
  // gmsh writes unplaced nodes at (1e21, 1e21, 1e21) and uses them in faces: topologically a valid
  // quad mesh, geometrically not a remesh of the input.
  std::ofstream(at("in.obj")) << kCubeTriangles;
  std::ofstream(at("q.obj")) << kCubeQuads;
  std::string far = kCubeQuads;
  far.replace(far.find("v 1 1 1\n"), 8, "v 1e21 1e21 1e21\n");
  std::ofstream(at("far.obj")) << far;
  Row good, bad;
  good.output_path = at("q.obj");
  good.metrics = metrics_for_files(at("in.obj"), at("q.obj"), 6);
  check_output_mesh(good);
  EXPECT_TRUE(good.valid_quad_mesh) << good.mesh_check;
  bad.output_path = at("far.obj");
  bad.metrics = metrics_for_files(at("in.obj"), at("far.obj"), 6);
  EXPECT_GT(bad.metrics.value("hausdorff", 0.0), kMaxHausdorffFraction);
  check_output_mesh(bad);
  EXPECT_FALSE(bad.valid_quad_mesh);
  EXPECT_NE(bad.mesh_check.find("vertices far off the input"), std::string::npos) << bad.mesh_check;
}

TEST_F(BenchRun, SeveralComponentOutputIsMeasuredFromTheMergedMesh) {
  // rsp-remesh's metrics.json of a multi-component input is {components, total} (no num_faces): the
  // row measures the merged OBJ against the input instead of reporting 0 faces (abc5 before).
  std::ofstream(at("in.obj")) << kCubeTriangles;
  std::ofstream(at("out.obj")) << kCubeQuads;
  std::ofstream(at("out.report.json")) << Json{{"status", "ok"}, {"config", {{"input", at("in.obj")}}}}.dump();
  std::ofstream(at("out.metrics.json"))
      << Json{{"components", Json::array()}, {"total", {{"num_quads", 6}, {"components_remeshed", 2}}}}.dump();
  ProcessResult p;
  p.started = true;
  p.exit_code = 0;
  const Row r = rsp_row("cube", 6, p, 60, at("out.obj"), at("log.txt"));
  EXPECT_EQ(r.status, "ok") << r.message;
  EXPECT_EQ(r.metrics.value("num_faces", 0), 6);
  EXPECT_EQ(r.metrics["interior_irregular"], 8);
  EXPECT_LT(r.metrics["hausdorff"].get<double>(), 1e-9);
  EXPECT_EQ(r.metrics["components_total"]["components_remeshed"], 2);
  EXPECT_TRUE(r.valid_quad_mesh) << r.mesh_check;
}

TEST_F(BenchRun, FailuresBecomeRowsWithStageAndErrorAndTheLoopGoesOn) {
  const auto bad = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_manifold_edge, dir);
  std::ofstream(at("in.obj")) << kCubeTriangles;
  std::ofstream(at("q.obj")) << kCubeQuads;
  std::ofstream(at("m.txt")) << "missing.obj\n" << bad.path << " name=nonmanifold\nin.obj name=cube faces=6\n";
  BenchConfig c = config();
  c.peers = {"copy=cp " + testing::quote(at("q.obj")) + " {output}", "ghost=no-such-remesher-xyz {input} {output} {faces}"};
  const Summary s = run_benchmark(c, read_manifest(at("m.txt")));
  ASSERT_EQ(s.models.size(), 3u);
  ASSERT_EQ(s.rows.size(), 9u);
  const Row* missing = s.find("missing", kOurs);
  ASSERT_NE(missing, nullptr);
  EXPECT_EQ(missing->status, "failed");
  EXPECT_EQ(missing->exit_code, 66);
  EXPECT_EQ(missing->stage, "load");
  EXPECT_EQ(missing->error, "missing_input");
  const Row* nm = s.find("nonmanifold", kOurs);
  EXPECT_EQ(nm->exit_code, 65);
  EXPECT_EQ(nm->stage, "load");
  EXPECT_EQ(nm->error, "bad_input_data");
  EXPECT_FALSE(nm->message.empty());
  // The generic peer copies the quad cube: measured against each input by our metrics.
  const Row* copy = s.find("cube", "copy");
  ASSERT_TRUE(copy->ok()) << copy->message;
  EXPECT_EQ(copy->faces(), 6);
  EXPECT_EQ(copy->target_faces, 6);
  EXPECT_TRUE(copy->valid_quad_mesh);
  EXPECT_NEAR(copy->angle("mean"), 0.0, 1e-9);
  EXPECT_EQ(s.find("missing", "copy")->status, "failed");  // no input to measure against
  EXPECT_EQ(s.find("missing", "copy")->stage, "metrics");
  EXPECT_EQ(s.find("cube", "ghost")->status, "skipped");
  EXPECT_NE(s.find("cube", "ghost")->message.find("no-such-remesher-xyz not found"), std::string::npos);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.aggregates[0].tool, kOurs);
  EXPECT_EQ(s.aggregates[2].skipped, 3);
}

TEST_F(BenchRun, TimeLimitKillsRspRemeshAndTheRowSaysSo) {
  core::write_obj(at("sphere.obj"), core::make_icosphere(4));
  std::ofstream(at("m.txt")) << "sphere.obj\n";
  BenchConfig c = config();
  c.time_limit_seconds = 0.02;
  const Summary s = run_benchmark(c, read_manifest(at("m.txt")));
  ASSERT_EQ(s.rows.size(), 1u);
  EXPECT_EQ(s.rows[0].status, "timeout");
  EXPECT_EQ(s.rows[0].error, "timeout");
  EXPECT_NE(s.rows[0].message.find("time limit 0.02 s exceeded"), std::string::npos);
  EXPECT_LT(s.rows[0].wall_seconds, 5.0);
  EXPECT_EQ(s.aggregates[0].ok, 0);
}

TEST_F(BenchRun, CommandLineWritesSummariesAndExitCodes) {
  std::ofstream(at("in.obj")) << kCubeTriangles;
  std::ofstream(at("q.obj")) << kCubeQuads;
  std::ofstream(at("m.txt")) << "in.obj name=cube faces=6\n";
  std::ofstream(at("gate_ok.json")) << R"({"models": {"cube": {"mean": 1}}})";
  // --no-ours: the peer is the only tool, the gate (on rsp-remesh rows) then fails: not in the run.
  auto r = bench("run --manifest m.txt --out o --no-ours --peer " + testing::quote("copy=cp q.obj {output}") +
                 " --gate gate_ok.json");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("[1/1] cube copy: ok, 6 faces (target 6)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("quality gate FAILED"), std::string::npos);
  EXPECT_NE(r.err.find("cube: not in the run"), std::string::npos);
  const Json j = Json::parse(testing::slurp(at("o/summary.json")));
  EXPECT_EQ(j["gate"]["passed"], false);
  EXPECT_EQ(j["rows"][0]["metrics"]["num_faces"], 6);
  EXPECT_NE(testing::slurp(at("o/summary.csv")).find("cube,copy,ok,"), std::string::npos);
  EXPECT_NE(testing::slurp(at("o/summary.md")).find("| cube | copy | ok | 6 |"), std::string::npos);

  EXPECT_EQ(bench("").status, 64);
  EXPECT_EQ(bench("run --manifest nowhere.txt --no-ours --peer x=cp {input} {output}").status, 64);  // split template
  EXPECT_EQ(bench("run --manifest nowhere.txt --out o2 --peer " + testing::quote("x=cp {input} {output}")).status, 66);
  std::ofstream(at("bad.json")) << R"({"target_faces": "many"})";
  r = bench("run bad.json --manifest m.txt");
  EXPECT_EQ(r.status, 78);
  EXPECT_NE(r.err.find("target_faces: must be a positive integer"), std::string::npos);
}

TEST(BenchSpeedResample, HitsTheTriangleCountExactly) {
  const core::Mesh base = core::make_icosphere(2);  // 320 triangles
  const core::Mesh finer = resample_mesh(base, 1000);
  EXPECT_EQ(finer.num_faces(), 1000);
  const core::Mesh coarser = resample_mesh(base, 200);
  EXPECT_EQ(coarser.num_faces(), 200);
  EXPECT_EQ(coarser.num_vertices(), 102);  // closed genus 0: V = F / 2 + 2
}

}  // namespace
}  // namespace rsp::pipeline::bench
