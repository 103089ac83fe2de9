// rsp-bench manifests and config: parsing, path resolution, errors naming file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "benchmarks/batch/bench_config.h"
#include "benchmarks/batch/manifest.h"
#include "core/error.h"
#include "tests/cli/cli_fixture.h"

namespace rsp::pipeline::bench {
namespace {
namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& f, core::ErrorCode* code = nullptr) {
  try {
    f();
  } catch (const core::Error& e) {
    if (code) *code = e.code();
    return e.what();
  }
  return "";
}

TEST(BenchManifest, ParsesPathsNamesFacesAndComments) {
  const auto e = parse_manifest(
      "# models\n"
      "meshes/a.obj\n"
      "\n"
      "  /abs/b.off name=bee faces=1200   # trailing comment\n"
      "c.stl faces=7\n",
      "/base", "m.txt");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].path, "/base/meshes/a.obj");
  EXPECT_EQ(e[0].name, "a");
  EXPECT_EQ(e[0].target_faces, 0);
  EXPECT_EQ(e[1].path, "/abs/b.off");
  EXPECT_EQ(e[1].name, "bee");
  EXPECT_EQ(e[1].target_faces, 1200);
  EXPECT_EQ(e[2].name, "c");
  EXPECT_EQ(e[2].target_faces, 7);
}

TEST(BenchManifest, ErrorsNameLineAndCause) {
  core::ErrorCode code{};
  EXPECT_NE(error_of([] { parse_manifest("a.obj\nb.obj colour=red\n", "", "m.txt"); }, &code)
                .find("m.txt:2: unknown key 'colour'"), std::string::npos);
  EXPECT_EQ(code, core::ErrorCode::bad_config);
  EXPECT_NE(error_of([] { parse_manifest("a.obj faces=-3\n", "", "m.txt"); }).find("m.txt:1: faces must be a positive integer, got '-3'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_manifest("a.obj faces=12x\n", "", "m.txt"); }).find("got '12x'"), std::string::npos);
  EXPECT_NE(error_of([] { parse_manifest("x/a.obj\ny/a.obj\n", "", "m.txt"); }).find("m.txt:2: model name 'a' appears twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_manifest("a.obj oops\n", "", "m.txt"); }).find("expected key=value"), std::string::npos);
}

class BenchManifestFiles : public testing::CliScratchTest {};

TEST_F(BenchManifestFiles, FolderListsMeshFilesSortedAndFileResolvesRelativeToItself) {
  fs::create_directories(at("meshes"));
  for (const char* f : {"b.off", "a.obj", "notes.txt", "c.STL"}) std::ofstream(at(std::string("meshes/") + f)) << "x";
  const auto e = read_manifest(at("meshes"));
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].name, "a");
  EXPECT_EQ(e[1].name, "b");
  EXPECT_EQ(e[2].name, "c");
  EXPECT_EQ(fs::path(e[2].path).filename(), "c.STL");

  std::ofstream(at("meshes/list.txt")) << "a.obj faces=10\n../other/z.obj\n";
  const auto m = read_manifest(at("meshes/list.txt"));
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].path, fs::path(at("meshes/a.obj")).lexically_normal().string());
  EXPECT_EQ(m[1].path, fs::path(at("other/z.obj")).lexically_normal().string());

  core::ErrorCode code{};
  error_of([&] { read_manifest(at("nope.txt")); }, &code);
  EXPECT_EQ(code, core::ErrorCode::missing_input);
  std::ofstream(at("empty.txt")) << "# nothing\n";
  EXPECT_NE(error_of([&] { read_manifest(at("empty.txt")); }).find("lists no model"), std::string::npos);
}

TEST_F(BenchManifestFiles, ConfigIsStrictAndResolvesPathsAgainstItsFolder) {
  std::ofstream(at("bench.json")) << R"({"manifest": "m.txt", "output_dir": "out", "target_faces": 900,
    "time_limit_seconds": 5, "set": ["stages.rsp.method=reference_frame"], "peers": ["gmsh", "x=cp {input} {output}"],
    "cache": false, "gate": "g.json"})";
  const BenchConfig c = read_bench_config(at("bench.json"));
  EXPECT_EQ(c.manifest, at("m.txt"));
  EXPECT_EQ(c.output_dir, at("out"));
  EXPECT_EQ(c.gate, at("g.json"));
  EXPECT_EQ(c.target_faces, 900);
  EXPECT_DOUBLE_EQ(c.time_limit_seconds, 5.0);
  ASSERT_EQ(c.set.size(), 1u);
  EXPECT_EQ(c.peers.size(), 2u);
  EXPECT_FALSE(c.cache);

  core::ErrorCode code{};
  EXPECT_NE(error_of([] { parse_bench_config(Json::parse(R"({"target_face": 3})"), "", "c.json"); }, &code)
                .find("c.json: target_face: unknown key"), std::string::npos);
  EXPECT_EQ(code, core::ErrorCode::bad_config);
  EXPECT_NE(error_of([] { parse_bench_config(Json::parse(R"({"target_faces": 0})"), "", "c.json"); }).find("positive integer"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_bench_config(Json::parse(R"({"peers": ["blender9"]})"), "", "c.json"); }).find("unknown peer 'blender9'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_bench_config(Json::parse(R"({"set": ["novalue"]})"), "", "c.json"); }).find("not KEY=VALUE"),
            std::string::npos);
}

}  // namespace
}  // namespace rsp::pipeline::bench
