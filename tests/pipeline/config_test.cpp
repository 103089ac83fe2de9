// Strict config: unknown keys (with suggestions), wrong types, ranges, enums, overrides, relative
// paths, malformed JSON, and that configs/default.json and docs/config.md match the option tables.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/error.h"
#include "pipeline/config.h"
#include "pipeline/config_reference.h"
#include "pipeline/load_adapter.h"
#include "pipeline/product.h"
#include "pipeline/suggest.h"
#include "pipeline_test_util.h"

namespace {
namespace core = rsp::core;
namespace pipeline = rsp::pipeline;
namespace tu = rsp::testing;
using pipeline::Config;
using pipeline::Json;
namespace fs = std::filesystem;

// Runs `f`, expects Error(code) and returns its message.
template <class F>
std::string error_of(F&& f, core::ErrorCode code = core::ErrorCode::bad_config) {
  try {
    f();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

class ConfigTest : public ::testing::Test {
 protected:
  pipeline::StageRegistry registry = pipeline::product_registry();
  tu::ScratchDir dir;

  std::string write_config(const std::string& text, const std::string& name = "c.json") {
    tu::spit(dir / name, text);
    return dir / name;
  }
  Config load(const std::string& text, const pipeline::ConfigOverrides& o = {}) {
    return pipeline::load_config(write_config(text), registry, o);
  }
  std::string load_error(const std::string& text, const pipeline::ConfigOverrides& o = {}) {
    return error_of([&] { load(text, o); });
  }
};

TEST(Suggest, LevenshteinAndClosestMatch) {
  EXPECT_EQ(pipeline::levenshtein("kitten", "sitting"), 3);
  EXPECT_EQ(pipeline::levenshtein("", "abc"), 3);
  EXPECT_EQ(pipeline::levenshtein("flaw", "lawn"), 2);
  std::vector<std::string> keys = {"allow_multiple_components", "degenerate_area_relative", "normalize"};
  EXPECT_EQ(pipeline::closest_match("alow_multiple_components", keys), "allow_multiple_components");
  EXPECT_EQ(pipeline::closest_match("normalise", keys), "normalize");
  EXPECT_EQ(pipeline::closest_match("zzz", keys), "");
}

TEST_F(ConfigTest, MinimalConfigFillsDefaults) {
  Config c = load(R"({"version": 1, "input": "m.obj", "output": "o.obj"})");
  EXPECT_EQ(c.version, 1);
  EXPECT_EQ(c.target.kind, pipeline::TargetSpec::Kind::faces);
  EXPECT_EQ(c.target.faces, 3000);
  EXPECT_TRUE(c.cache.enabled);
  const Json& load_opts = c.stage_options("load");
  EXPECT_EQ(load_opts["allow_multiple_components"], true);
  EXPECT_DOUBLE_EQ(load_opts["degenerate_area_relative"].get<double>(), 1e-12);
  EXPECT_EQ(load_opts["normalize"], true);
  EXPECT_EQ(load_opts.size(), pipeline::load_options_table().specs().size());
}

TEST_F(ConfigTest, RelativePathsResolveAgainstConfigDirectory) {
  fs::create_directories(dir / "sub");
  std::string path = dir / "sub/c.json";
  tu::spit(path, R"({"version": 1, "input": "../meshes/m.obj", "output": "out/o.ply",
                          "cache": {"dir": "cachedir"}})");
  Config c = pipeline::load_config(path, registry);
  std::string base = fs::canonical(dir.path()).string();
  EXPECT_EQ(fs::path(c.input), fs::path(dir.path()) / "meshes/m.obj");
  EXPECT_EQ(fs::path(c.output), fs::path(dir.path()) / "sub/out/o.ply");
  EXPECT_EQ(fs::path(c.cache.dir), fs::path(dir.path()) / "sub/cachedir");
  EXPECT_TRUE(fs::path(c.input).is_absolute());
  Config abs = load(R"({"version": 1, "input": "/abs/m.obj"})");
  EXPECT_EQ(abs.input, "/abs/m.obj");
}

TEST_F(ConfigTest, UnknownStageOptionNamesPathAndSuggestion) {
  std::string msg = load_error(R"({"version": 1, "stages": {"load": {"alow_multiple_components": true}}})");
  EXPECT_NE(msg.find("stages.load.alow_multiple_components"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'allow_multiple_components'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dir / "c.json"), std::string::npos) << msg;
}

TEST_F(ConfigTest, UnknownKeysAtEveryLevel) {
  std::string top = load_error(R"({"version": 1, "ouput": "x.obj"})");
  EXPECT_NE(top.find("ouput: unknown key 'ouput' (did you mean 'output'?)"), std::string::npos) << top;
  std::string stage = load_error(R"({"version": 1, "stages": {"lod": {}}})");
  EXPECT_NE(stage.find("stages.lod: unknown stage 'lod' (did you mean 'load'?)"), std::string::npos) << stage;
  std::string cache = load_error(R"({"version": 1, "cache": {"enable": false}})");
  EXPECT_NE(cache.find("cache.enable"), std::string::npos) << cache;
  EXPECT_NE(cache.find("did you mean 'enabled'"), std::string::npos) << cache;
  std::string far = load_error(R"({"version": 1, "stages": {"load": {"qqqqqqqqqq": 1}}})");
  EXPECT_NE(far.find("valid keys: allow_multiple_components, degenerate_area_relative"), std::string::npos) << far;
}

TEST_F(ConfigTest, WrongTypesAreNamed) {
  std::string b = load_error(R"({"version": 1, "stages": {"load": {"allow_multiple_components": 1}}})");
  EXPECT_NE(b.find("stages.load.allow_multiple_components: expected a boolean (true or false), got number 1"),
            std::string::npos) << b;
  std::string n = load_error(R"({"version": 1, "stages": {"load": {"degenerate_area_relative": "small"}}})");
  EXPECT_NE(n.find("stages.load.degenerate_area_relative: expected a number, got string \"small\""),
            std::string::npos) << n;
  std::string i = load_error(R"({"version": 1, "target": {"faces": 2.5}})");
  EXPECT_NE(i.find("target.faces: expected an integer, got number 2.5"), std::string::npos) << i;
  std::string o = load_error(R"({"version": 1, "stages": {"load": 3}})");
  EXPECT_NE(o.find("stages.load: expected an object"), std::string::npos) << o;
  std::string p = load_error(R"({"version": 1, "input": 5})");
  EXPECT_NE(p.find("input: expected a path string, got number 5"), std::string::npos) << p;
}

TEST_F(ConfigTest, OutOfRangeValues) {
  std::string a = load_error(R"({"version": 1, "stages": {"load": {"degenerate_area_relative": -1}}})");
  EXPECT_NE(a.find("stages.load.degenerate_area_relative: value -1 is out of range (must be [0, 0.01])"),
            std::string::npos) << a;
  std::string f = load_error(R"({"version": 1, "target": {"faces": 0}})");
  EXPECT_NE(f.find("target.faces: value 0 is out of range (must be >= 1)"), std::string::npos) << f;
  std::string l = load_error(R"({"version": 1, "target": {"edge_length": 0}})");
  EXPECT_NE(l.find("target.edge_length: value 0 is out of range (must be > 0)"), std::string::npos) << l;
  // Integral floats are accepted for integers.
  EXPECT_EQ(load(R"({"version": 1, "target": {"faces": 2e3}})").target.faces, 2000);
}

TEST_F(ConfigTest, VersionAndTargetRules) {
  EXPECT_NE(load_error(R"({"input": "m.obj"})").find("version: missing"), std::string::npos);
  EXPECT_NE(load_error(R"({"version": 2})").find("unsupported config version 2"), std::string::npos);
  EXPECT_NE(load_error(R"({"version": 1, "target": {"faces": 10, "edge_length": 0.1}})").find("not both"),
            std::string::npos);
  EXPECT_NE(load_error(R"({"version": 1, "target": {}})").find("exactly one of 'faces' or 'edge_length'"),
            std::string::npos);
  Config c = load(R"({"version": 1, "target": {"edge_length": 0.25}})");
  EXPECT_EQ(c.target.kind, pipeline::TargetSpec::Kind::edge_length);
  EXPECT_DOUBLE_EQ(c.target.edge_length, 0.25);
  EXPECT_NE(load_error(R"({"version": 1, "output": "o.stl"})").find("unsupported extension '.stl'"),
            std::string::npos);
}

TEST_F(ConfigTest, MalformedJsonReportsLineAndColumn) {
  std::string msg = load_error("{\n  \"version\": 1,\n  \"input\": \"m.obj\"\n  \"output\": \"o.obj\"\n}\n");
  // Line 4 lacks the comma before it; the position is the end of the unexpected token (as nlohmann).
  EXPECT_NE(msg.find(dir / "c.json" + ":4:10: malformed JSON: syntax error while parsing object - unexpected string literal"),
            std::string::npos) << msg;
  std::string trailing = load_error("{\"version\": 1,}");
  EXPECT_NE(trailing.find(":1:15: malformed JSON"), std::string::npos) << trailing;
  std::string dup = load_error(R"({"version": 1, "stages": {"load": {"normalize": true, "normalize": false}}})");
  EXPECT_NE(dup.find("stages.load.normalize: duplicate key"), std::string::npos) << dup;
  std::string top = load_error("[1, 2]");
  EXPECT_NE(top.find("expected a JSON object at the top level"), std::string::npos) << top;
}

TEST_F(ConfigTest, MissingConfigFileIsMissingInput) {
  std::string msg = error_of([&] { pipeline::load_config(dir / "none.json", registry); },
                             core::ErrorCode::missing_input);
  EXPECT_NE(msg.find("config file not found"), std::string::npos);
}

TEST_F(ConfigTest, SetOverridesAreTypedByTheOptionTable) {
  pipeline::ConfigOverrides o;
  o.set = {"stages.load.degenerate_area_relative=1e-10", "stages.load.allow_multiple_components=true",
           "target.edge_length=0.5", "cache.enabled=false"};
  Config c = load(R"({"version": 1, "target": {"faces": 100}})", o);
  EXPECT_DOUBLE_EQ(c.stage_options("load")["degenerate_area_relative"].get<double>(), 1e-10);
  EXPECT_EQ(c.stage_options("load")["allow_multiple_components"], true);
  EXPECT_EQ(c.target.kind, pipeline::TargetSpec::Kind::edge_length);  // replaces faces
  EXPECT_DOUBLE_EQ(c.target.edge_length, 0.5);
  EXPECT_FALSE(c.cache.enabled);

  auto set_error = [&](const std::string& s) {
    pipeline::ConfigOverrides bad;
    bad.set = {s};
    return load_error(R"({"version": 1})", bad);
  };
  EXPECT_NE(set_error("stages.load.degenerate_area_relative=abc").find("expected a number"), std::string::npos);
  EXPECT_NE(set_error("stages.load.normalize=yes").find("expected true or false"), std::string::npos);
  EXPECT_NE(set_error("target.faces=12.5").find("expected an integer"), std::string::npos);
  EXPECT_NE(set_error("stages.load.normalise=true").find("did you mean 'normalize'"), std::string::npos);
  EXPECT_NE(set_error("stages.laod.normalize=true").find("did you mean 'load'"), std::string::npos);
  EXPECT_NE(set_error("stages.load.degenerate_area_relative=1").find("out of range"), std::string::npos);
  EXPECT_NE(set_error("targt.faces=3").find("did you mean 'target'"), std::string::npos);
  std::string no_eq = error_of([&] {
    pipeline::ConfigOverrides bad;
    bad.set = {"stages.load.normalize"};
    load(R"({"version": 1})", bad);
  }, core::ErrorCode::usage);
  EXPECT_NE(no_eq.find("KEY=VALUE"), std::string::npos);
}

TEST_F(ConfigTest, CommandLinePathsResolveAgainstCurrentDirectory) {
  pipeline::ConfigOverrides o;
  o.input = "rel/m.obj";
  o.cache_dir = "c";
  o.set = {"output=x/o.obj"};
  Config c = load(R"({"version": 1, "input": "ignored.obj"})", o);
  EXPECT_EQ(fs::path(c.input), fs::current_path() / "rel/m.obj");
  EXPECT_EQ(fs::path(c.output), fs::current_path() / "x/o.obj");
  EXPECT_EQ(fs::path(c.cache.dir), fs::current_path() / "c");
}

TEST_F(ConfigTest, PrintedConfigRoundTrips) {
  Config c = load(R"({"version": 1, "input": "m.obj", "output": "o.obj", "target": {"edge_length": 0.1},
                      "stages": {"load": {"normalize": false}}})");
  Json printed = c.to_json();
  EXPECT_EQ(printed["stages"]["load"].size(), c.stage_options("load").size());
  EXPECT_EQ(printed["stages"]["load"]["normalize"], false);
  std::string again_path = write_config(printed.dump(2), "printed.json");
  Config again = pipeline::load_config(again_path, registry);
  EXPECT_EQ(again.to_json(), printed);
}

TEST_F(ConfigTest, BuiltinDefaultMatchesConfigsDefaultJson) {
  std::string path = std::string(RSP_SOURCE_DIR) + "/configs/default.json";
  ASSERT_TRUE(fs::exists(path));
  Json file = pipeline::parse_json_strict(tu::slurp(path), path);
  EXPECT_EQ(file, pipeline::builtin_default_json(registry))
      << "regenerate configs/default.json from the option tables";
  Config c = pipeline::load_config(path, registry);  // and it is a valid config
  EXPECT_EQ(c.stage_options("load"), pipeline::builtin_default_config(registry).stage_options("load"));
}

TEST_F(ConfigTest, DocsConfigMdMatchesOptionTables) {
  std::string path = std::string(RSP_SOURCE_DIR) + "/docs/config.md";
  ASSERT_TRUE(fs::exists(path));
  std::string generated = pipeline::config_reference_markdown(registry);
  EXPECT_EQ(tu::slurp(path), generated) << "regenerate with: rsp-remesh --config-reference > docs/config.md";
  EXPECT_NE(generated.find("`stages.load.degenerate_area_relative` | number, [0, 0.01] | `1e-12`"),
            std::string::npos);
}

// An enum option, as later stages will declare them.
enum class Solver { newton, gauss_newton };
struct EnumOptions {
  Solver solver = Solver::newton;
  int iterations = 10;
};

TEST(OptionTable, EnumsAreStrictAndRoundTrip) {
  pipeline::OptionTable<EnumOptions> table("demo");
  table.enumeration("solver", &EnumOptions::solver, {{"newton", Solver::newton}, {"gauss_newton", Solver::gauss_newton}},
                    "Solver.")
      .integer("iterations", &EnumOptions::iterations, "Iterations.", pipeline::Range::between(1, 100));
  EXPECT_EQ(table.defaults(), (Json{{"solver", "newton"}, {"iterations", 10}}));
  EnumOptions o = table.parse(Json{{"solver", "gauss_newton"}, {"iterations", 7}}, "stages.demo", "");
  EXPECT_EQ(o.solver, Solver::gauss_newton);
  EXPECT_EQ(o.iterations, 7);
  EXPECT_EQ(table.to_json(o), (Json{{"solver", "gauss_newton"}, {"iterations", 7}}));
  std::string msg = error_of([&] { table.parse(Json{{"solver", "gaus_newton"}}, "stages.demo", ""); });
  EXPECT_NE(msg.find("stages.demo.solver: invalid value \"gaus_newton\" (choices: newton, gauss_newton); "
                     "did you mean \"gauss_newton\"?"),
            std::string::npos) << msg;
  std::string range = error_of([&] { table.parse(Json{{"iterations", 101}}, "stages.demo", ""); });
  EXPECT_NE(range.find("stages.demo.iterations: value 101 is out of range (must be [1, 100])"), std::string::npos)
      << range;
  EXPECT_EQ(pipeline::OptionSchema::parse_override_text(*table.find("iterations"), "1e1", "x"), Json(10));
}

}  // namespace
