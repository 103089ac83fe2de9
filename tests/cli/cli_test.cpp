// Runs the rsp-remesh binary: exit statuses (sysexits.h style), messages, outputs and reports.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "tests/cli/cli_fixture.h"
#include "tests/support/bad_meshes.h"

namespace {
namespace fs = std::filesystem;
using rsp::testing::CliRun;
using rsp::testing::quote;
using rsp::testing::slurp;
using Json = nlohmann::json;

void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
std::string spot() { return std::string(RSP_SOURCE_DIR) + "/examples/spot.obj"; }

class CliTest : public rsp::testing::CliScratchTest {
 protected:
  std::string write_config(const Json& j, const std::string& name = "c.json") {
    spit(at(name), j.dump(2));
    return at(name);
  }
  Json spot_config(const std::string& output = "res/spot_out.obj") const {
    return {{"version", 1}, {"input", spot()}, {"output", output}, {"cache", {{"dir", "cache"}}}};
  }

  // A small closed cube (side 2, 4 segments per edge) for the tests that run the whole pipeline
  // several times (spot takes ~2 s per full run).
  std::string cube() {
    if (!fs::exists(at("cube.obj"))) rsp::core::write_obj(at("cube.obj"), rsp::core::make_cube(4));
    return at("cube.obj");
  }
};

TEST_F(CliTest, HelpAndVersion) {
  for (const char* flag : {"--help", "-h"}) {
    CliRun r = rsp(flag);
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.out.rfind("usage: rsp-remesh CONFIG.json [flags]", 0), 0u) << r.out;
    for (const char* f : {"--input", "--output", "--set", "--cache-dir", "--no-cache", "--force", "--until",
                          "--print-config", "78 bad config"}) {
      EXPECT_NE(r.out.find(f), std::string::npos) << f;
    }
  }
  CliRun v = rsp("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_TRUE(std::regex_match(v.out, std::regex("rsp-remesh [0-9]+\\.[0-9]+\\.[0-9]+\n"))) << v.out;
}

TEST_F(CliTest, UsageErrorsExit64) {
  write_config(spot_config());
  struct Case {
    std::string args, fragment;
  };
  std::vector<Case> cases = {
      {"", "no config file and no --input given"},
      {"--bogus", "unknown option --bogus"},
      {"--inpt x.obj", "unknown option --inpt (did you mean --input?)"},
      {"--input", "--input needs a value"},
      {"c.json c.json", "more than one config file given"},
      {"c.json --until lod", "--until lod: unknown stage (did you mean 'load'?)"},
      {"c.json --force lood", "--force lood: unknown stage (did you mean 'load'?)"},
      {"--help=1", "--help takes no value"},
      {"c.json --set stages.load.normalize", "--set expects KEY=VALUE"},
      {"--output o.obj", "no config file and no --input given"},
  };
  for (const auto& c : cases) {
    CliRun r = rsp(c.args);
    EXPECT_EQ(r.status, 64) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("error: " + c.fragment), std::string::npos) << c.args << "\n" << r.err;
  }
  CliRun no_output = rsp("--input " + quote(spot()));
  EXPECT_EQ(no_output.status, 64);
  EXPECT_NE(no_output.err.find("no output"), std::string::npos);
}

TEST_F(CliTest, MissingInputExit66WithFailureReport) {
  CliRun r = rsp("--input nothere.obj --output out/o.obj --cache-dir cache");
  EXPECT_EQ(r.status, 66) << r.err;
  EXPECT_NE(r.err.find("error: stage load failed: " + at("nothere.obj") + ": input mesh file does not exist"),
            std::string::npos) << r.err;
  Json report = Json::parse(slurp(at("out/o.report.json")));
  EXPECT_EQ(report["status"], "failed");
  EXPECT_EQ(report["stage"], "load");
  EXPECT_EQ(report["exit_code"], 66);
  EXPECT_EQ(report["error"], "missing_input");
  EXPECT_FALSE(fs::exists(at("out/o.obj")));

  CliRun cfg = rsp("nothere.json");
  EXPECT_EQ(cfg.status, 66);
  EXPECT_NE(cfg.err.find("config file not found: nothere.json"), std::string::npos) << cfg.err;
}

TEST_F(CliTest, EveryBadMeshKindGivesItsSpecificError) {
  fs::create_directories(at("bad"));
  for (auto kind : rsp::testing::all_bad_mesh_kinds()) {
    rsp::testing::BadMeshCase c = rsp::testing::write_bad_mesh(kind, at("bad"));
    std::string out = "res/" + c.name + ".obj";
    CliRun r = rsp("--input " + quote(c.path) + " --output " + out + " --no-cache");
    EXPECT_EQ(r.status, rsp::core::exit_status(c.code)) << c.name << "\n" << r.err;
    EXPECT_NE(r.err.find("error: stage load failed: "), std::string::npos) << c.name << "\n" << r.err;
    for (const auto& fragment : c.message_fragments) {
      EXPECT_NE(r.err.find(fragment), std::string::npos) << c.name << ": missing '" << fragment << "' in\n" << r.err;
    }
    Json report = Json::parse(slurp(at("res/" + c.name + ".report.json")));
    EXPECT_EQ(report["status"], "failed") << c.name;
    EXPECT_EQ(report["stage"], "load") << c.name;
    EXPECT_EQ(report["exit_code"], rsp::core::exit_status(c.code)) << c.name;
    EXPECT_FALSE(fs::exists(at(out))) << c.name;
  }
  // Sanity: the bad cases cover both 65 (data) and 66 (missing file).
  EXPECT_EQ(rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_manifold_edge, at("bad")).code,
            rsp::core::ErrorCode::bad_input_data);
}

TEST_F(CliTest, MultipleComponentsAcceptedWhenAllowed) {
  fs::create_directories(at("bad"));
  auto c = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::multiple_components, at("bad"));
  CliRun r = rsp("--input " + quote(c.path) + " --output o.obj --no-cache --until load"
                 " --set stages.load.allow_multiple_components=true");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("2 component(s)"), std::string::npos) << r.err;
  // Each component runs the chain on its own. The two octahedra have only sharp edges, so every
  // face is feature-aligned (all odd cones free, stages/rsp); quantize then has no free variable
  // left in some solves (a 0 x 0 system, which used to crash CHOLMOD). Both parts are remeshed.
  CliRun full = rsp("--input " + quote(c.path) + " --output o.obj --no-cache --set stages.load.allow_multiple_components=true");
  EXPECT_EQ(full.status, 0) << full.err;
  EXPECT_NE(full.err.find("components 2: 2 remeshed, 0 kept as triangles"), std::string::npos) << full.err;
  EXPECT_NE(full.err.find("(pure quad)"), std::string::npos) << full.err;
}

TEST_F(CliTest, BadConfigExit78NamesThePath) {
  struct Case {
    std::string text, fragment;
  };
  std::string good_io = "\"input\": \"" + spot() + "\", \"output\": \"o.obj\"";
  std::vector<Case> cases = {
      {"{\"version\": 1, " + good_io + ", \"stages\": {\"load\": {\"alow_multiple_components\": true}}}",
       "stages.load.alow_multiple_components: unknown key 'alow_multiple_components' (did you mean "
       "'allow_multiple_components'?)"},
      {"{\"version\": 1, " + good_io + ", \"stages\": {\"load\": {\"normalize\": \"yes\"}}}",
       "stages.load.normalize: expected a boolean (true or false), got string \"yes\""},
      {"{\"version\": 1, " + good_io + ", \"target\": {\"faces\": -3}}",
       "target.faces: value -3 is out of range (must be >= 1)"},
      {"{\n\"version\": 1,\n" + good_io + ",,\n}", "c.json:3:"},
      {"{\"version\": 1, \"input\": \"" + spot() + "\"}", "no output: set \"output\" in the config"},
  };
  for (const auto& c : cases) {
    spit(at("c.json"), c.text);
    CliRun r = rsp("c.json");
    EXPECT_EQ(r.status, 78) << c.text << "\n" << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.text << "\n" << r.err;
  }
  write_config(spot_config());
  CliRun set = rsp("c.json --set stages.load.degenerate_area_relative=0.5");
  EXPECT_EQ(set.status, 78);
  EXPECT_NE(set.err.find("stages.load.degenerate_area_relative: value 0.5 is out of range"), std::string::npos)
      << set.err;
  EXPECT_FALSE(fs::exists(at("res/spot_out.obj")));
}

TEST_F(CliTest, UnwritableOutputExit74) {
  spit(at("blocker"), "a regular file, not a directory");
  CliRun r = rsp("--input " + quote(spot()) + " --output blocker/o.obj --no-cache");
  EXPECT_EQ(r.status, 74) << r.err;
  EXPECT_NE(r.err.find("cannot create output directory " + at("blocker")), std::string::npos) << r.err;
  fs::create_directories(at("isdir.obj"));
  CliRun d = rsp("--input " + quote(spot()) + " --output isdir.obj --no-cache");
  EXPECT_EQ(d.status, 74) << d.err;
  EXPECT_NE(d.err.find("is a directory"), std::string::npos) << d.err;
}

TEST_F(CliTest, SuccessPrintsParametersStagesAndOutput) {
  write_config(spot_config());
  CliRun r = rsp("c.json");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string out = at("res/spot_out.obj");
  ASSERT_TRUE(fs::exists(out));
  // Parameters first, then the stage line, then derived goals and where the output went.
  auto pos = [&](const std::string& s) { return r.err.find(s); };
  ASSERT_NE(pos("target    3000 quads"), std::string::npos) << r.err;
  ASSERT_NE(pos("stages.load: allow_multiple_components=true"), std::string::npos) << r.err;
  ASSERT_NE(pos("(computed)  2930 vertices, 5856 triangles, genus 0"), std::string::npos) << r.err;
  ASSERT_NE(pos("goals     3000 quads, edge length"), std::string::npos) << r.err;
  ASSERT_NE(pos("output    written to " + out), std::string::npos) << r.err;
  EXPECT_LT(pos("target    3000 quads"), pos("(computed)"));
  EXPECT_LT(pos("(computed)"), pos("written to"));
  Json report = Json::parse(slurp(at("res/spot_out.report.json")));
  EXPECT_EQ(report["status"], "ok");
  EXPECT_EQ(report["stages"][0]["stage"], "load");
  EXPECT_EQ(report["stages"][0]["summary"]["faces"], 5856);
  EXPECT_EQ(report["output"], out);

  std::string first = slurp(out);
  CliRun again = rsp("c.json");
  EXPECT_EQ(again.status, 0);
  EXPECT_NE(again.err.find("(cached)"), std::string::npos) << again.err;
  EXPECT_EQ(again.err.find("(computed)"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(out), first);  // byte-identical
  CliRun forced = rsp("c.json --force load -q");
  EXPECT_EQ(forced.status, 0);
  EXPECT_TRUE(forced.err.empty()) << forced.err;  // quiet
  EXPECT_EQ(slurp(out), first);
}

TEST_F(CliTest, InputModeWithDefaultsAndNoCache) {
  CliRun r = rsp("--input " + quote(cube()) + " --output o.ply --cache-dir mycache --set target.edge_length=0.5");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(at("o.ply")));
  EXPECT_NE(r.err.find("config    <built-in default config>"), std::string::npos);
  EXPECT_NE(r.err.find("target    edge length 0.5"), std::string::npos) << r.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(at("mycache/load")), fs::directory_iterator()), 1);

  CliRun n = rsp("--input " + quote(cube()) + " --output p.obj --cache-dir other --no-cache --set target.faces=24");
  ASSERT_EQ(n.status, 0) << n.err;
  EXPECT_TRUE(fs::exists(at("p.obj")));
  EXPECT_FALSE(fs::exists(at("other")));
  EXPECT_NE(n.err.find("(disabled)"), std::string::npos);
}

TEST_F(CliTest, PrintConfigShowsResolvedValuesAndRunsNothing) {
  write_config(spot_config());
  CliRun r = rsp("c.json --print-config --set stages.load.degenerate_area_relative=1e-10");
  ASSERT_EQ(r.status, 0) << r.err;
  Json j = Json::parse(r.out);
  EXPECT_EQ(j["input"], spot());
  EXPECT_EQ(j["output"], at("res/spot_out.obj"));
  EXPECT_EQ(j["cache"]["dir"], at("cache"));
  EXPECT_DOUBLE_EQ(j["stages"]["load"]["degenerate_area_relative"].get<double>(), 1e-10);
  EXPECT_EQ(j["stages"]["load"]["normalize"], true);  // default filled in
  EXPECT_EQ(j["target"]["faces"], 3000);
  EXPECT_FALSE(fs::exists(at("res")));

  // The printed config is itself a valid config giving the same resolution.
  spit(at("printed.json"), r.out);
  CliRun again = rsp("printed.json --print-config");
  EXPECT_EQ(again.status, 0);
  EXPECT_EQ(Json::parse(again.out), j);

  CliRun def = rsp("--default-config");
  EXPECT_EQ(def.status, 0);
  EXPECT_EQ(Json::parse(def.out), Json::parse(slurp(std::string(RSP_SOURCE_DIR) + "/configs/default.json")));
  CliRun ref = rsp("--config-reference");
  EXPECT_EQ(ref.status, 0);
  EXPECT_EQ(ref.out, slurp(std::string(RSP_SOURCE_DIR) + "/docs/config.md"));
}

TEST_F(CliTest, BundledExampleConfigIsValid) {
  CliRun r = rsp(quote(std::string(RSP_SOURCE_DIR) + "/examples/spot.json") + " --print-config");
  ASSERT_EQ(r.status, 0) << r.err;
  Json j = Json::parse(r.out);
  EXPECT_EQ(fs::path(j["input"].get<std::string>()), fs::path(RSP_SOURCE_DIR) / "examples/spot.obj");
  EXPECT_EQ(fs::path(j["output"].get<std::string>()).filename(), "spot_out.obj");
}

TEST_F(CliTest, TwoConcurrentProcessesOnOneCacheDir) {
  for (int round = 0; round < 3; ++round) {
    std::string set = " --set stages.load.degenerate_area_relative=" + std::to_string(round + 1) + "e-13 --set target.faces=96";
    std::string base = quote(RSP_REMESH_BINARY) + " --input " + quote(cube()) + " --cache-dir shared -q" + set;
    std::string script = "cd " + quote(dir) + " && (" + base + " --output a" + std::to_string(round) +
                         ".obj & pa=$!; " + base + " --output b" + std::to_string(round) +
                         ".obj & pb=$!; wait $pa; ea=$?; wait $pb; eb=$?; echo $ea $eb > codes)";
    ASSERT_EQ(std::system(script.c_str()), 0);
    EXPECT_EQ(slurp(at("codes")), "0 0\n") << "round " << round;
    std::string a = slurp(at("a" + std::to_string(round) + ".obj"));
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, slurp(at("b" + std::to_string(round) + ".obj")));
  }
  int entries = 0;
  for (const auto& e : fs::directory_iterator(at("shared/load"))) {
    EXPECT_NE(e.path().filename().string()[0], '.') << "leftover " << e.path();
    EXPECT_TRUE(fs::exists(e.path() / "manifest.json"));
    ++entries;
  }
  EXPECT_EQ(entries, 3);
  CliRun r = rsp("--input " + quote(cube()) + " --cache-dir shared --output c.obj --set stages.load.degenerate_area_relative=1e-13");
  EXPECT_NE(r.err.find("(cached)"), std::string::npos) << r.err;
}

// The bundled example runs every stage of the product pipeline; debug OBJs are printed and exist.
TEST_F(CliTest, ExampleConfigRunsEveryStageAndPrintsDebugObjs) {
  const std::string example = quote(std::string(RSP_SOURCE_DIR) + "/examples/spot.json");
  CliRun r = rsp(example + " --output o.obj --cache-dir c --set stages.features.write_debug_obj=true"
                 " --set stages.frame_field.write_debug_obj=true --set stages.cut.write_debug_obj=true"
                 " --set stages.integrate.write_debug_obj=true");
  ASSERT_EQ(r.status, 0) << r.err;
  std::smatch m;
  for (const char* stage : {"load", "features", "frame_field", "rsp", "cut", "integrate", "quantize", "extract"}) {
    std::regex line(std::string("\\n") + stage + " +[0-9.]+ s  \\(computed\\)  [^\\n]+");
    EXPECT_TRUE(std::regex_search(r.err, m, line)) << stage << "\n" << r.err;
  }
  EXPECT_NE(r.err.find(" sharp edges ("), std::string::npos) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, m, std::regex("frame_field .*smooth, ([0-9]+) cone\\(s\\)"))) << r.err;
  std::regex debug("debug OBJ: (" + at("c") + "/(features|frame_field|cut|integrate)/[0-9a-f]{64}/[a-z_]+\\.obj)");
  int debug_files = 0;
  for (auto it = std::sregex_iterator(r.err.begin(), r.err.end(), debug); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(fs::exists((*it)[1].str())) << (*it)[1];
    ++debug_files;
  }
  EXPECT_EQ(debug_files, 4) << r.err;
  EXPECT_NE(r.err.find("output    written to " + at("o.obj") + " (mesh of stage extract)"), std::string::npos)
      << r.err;
  Json report = Json::parse(slurp(at("o.report.json")));
  EXPECT_EQ(report["output_stage"], "extract");
  ASSERT_EQ(report["stages"].size(), 8u);
  // spot: a pure quad mesh, genus 0 kept, with the quad count quantize planned: the 3000 of the
  // target, or about twice that per sqrt(2) scale growth step quantize needed for a valid map.
  const Json& metrics = report["stages"][7]["summary"]["metrics"];
  EXPECT_DOUBLE_EQ(metrics["quad_fraction"].get<double>(), 1.0);
  EXPECT_EQ(metrics["euler_output"], 2);
  EXPECT_EQ(metrics["num_faces"], report["stages"][6]["summary"]["expected_quads"]);
  const int growth_steps = report["stages"][6]["summary"]["scale_steps"].get<int>();
  EXPECT_LE(growth_steps, 2);
  EXPECT_NEAR(metrics["face_count_ratio"].get<double>(), std::pow(2.0, growth_steps), 0.15 * std::pow(2.0, growth_steps));
  EXPECT_EQ(report["stages"][2]["stage"], "frame_field");
  EXPECT_EQ(report["stages"][2]["summary"]["index_sum"], 2.0);  // spot: genus 0

  CliRun until = rsp(example + " --output o2.obj --cache-dir c --until features");
  ASSERT_EQ(until.status, 0) << until.err;
  EXPECT_NE(until.err.find("stopped after features (--until); no output written"), std::string::npos) << until.err;
  EXPECT_EQ(until.err.find("frame_field  "), std::string::npos) << until.err;
  EXPECT_FALSE(fs::exists(at("o2.obj")));

  CliRun bad = rsp(example + " --output o3.obj --set stages.frame_field.mode=smoth");
  EXPECT_EQ(bad.status, 78) << bad.err;
  EXPECT_NE(bad.err.find("did you mean \"smooth\"?"), std::string::npos) << bad.err;
}

}  // namespace
