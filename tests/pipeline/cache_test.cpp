// Artifact cache and runner: hits, partial invalidation, corrupt entries, --force/--until/--no-cache,
// concurrent processes on one cache dir, determinism.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "core/mesh_io.h"
#include "pipeline/cache.h"
#include "pipeline/config.h"
#include "pipeline/load_adapter.h"
#include "pipeline/mesh_artifact.h"
#include "pipeline/product.h"
#include "pipeline/runner.h"
#include "pipeline_test_util.h"

namespace {
namespace core = rsp::core;
namespace pipeline = rsp::pipeline;
namespace tu = rsp::testing;
using pipeline::Config;
using pipeline::Json;
using pipeline::RunOptions;
using pipeline::RunResult;
namespace fs = std::filesystem;

class CacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Runner mechanics on a two-stage pipeline (load + the test stage); the product stages after
    // load are covered by product_stages_test.cpp.
    pipeline::register_load_stage(registry);
    tu::register_scale_stage(registry);
    core::set_log_level(core::LogLevel::quiet);
  }
  void TearDown() override { core::set_log_level(core::LogLevel::info); }

  Config config(const std::vector<std::string>& sets = {}, const std::string& output = "out.obj") {
    pipeline::ConfigOverrides o;
    o.set = sets;
    Json raw = {{"version", 1},
                {"input", tu::spot_path()},
                {"output", output},
                {"cache", {{"dir", "cache"}}}};
    return pipeline::resolve_config(raw, dir.path(), "test", registry, o);
  }
  RunResult run(const Config& c, RunOptions o = {}) { return pipeline::run_pipeline(c, registry, o); }

  std::vector<std::string> entries(const std::string& stage) {
    std::vector<std::string> names;
    fs::path d = fs::path(dir.path()) / "cache" / stage;
    if (!fs::exists(d)) return names;
    for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  pipeline::StageRegistry registry;
  tu::ScratchDir dir;
};

TEST_F(CacheTest, SecondRunIsServedFromCache) {
  int runs0 = tu::scale_stage_runs();
  RunResult first = run(config());
  ASSERT_EQ(first.stages.size(), 2u);
  EXPECT_FALSE(first.stages[0].cached);
  EXPECT_FALSE(first.stages[1].cached);
  EXPECT_TRUE(first.output_written);
  EXPECT_EQ(first.stages[0].summary["faces"], 5856);
  EXPECT_EQ(first.stages[0].summary["genus"], 0);
  EXPECT_EQ(tu::scale_stage_runs(), runs0 + 1);
  EXPECT_EQ(entries("load").size(), 1u);
  std::string out1 = tu::slurp(dir / "out.obj");

  RunResult second = run(config());
  EXPECT_TRUE(second.stages[0].cached);
  EXPECT_TRUE(second.stages[1].cached);
  EXPECT_EQ(second.stages[0].key, first.stages[0].key);
  EXPECT_EQ(second.stages[0].summary, first.stages[0].summary);  // summary kept in the manifest
  EXPECT_EQ(tu::scale_stage_runs(), runs0 + 1);              // not recomputed
  EXPECT_EQ(tu::slurp(dir / "out.obj"), out1);               // output from cache is identical

  // The manifest records options, inputs, file hashes and timing.
  Json m = Json::parse(tu::slurp(second.stages[1].cache_dir + "/manifest.json"));
  EXPECT_EQ(m["stage"], "scale");
  EXPECT_EQ(m["inputs"]["load"], first.stages[0].key);
  EXPECT_EQ(m["options"]["factor"], 1.0);
  EXPECT_EQ(m["files"]["mesh.bin"]["sha256"].get<std::string>().size(), 64u);
  EXPECT_GE(m["timing"]["seconds"].get<double>(), 0.0);
}

TEST_F(CacheTest, ChangingALateOptionRerunsOnlyThatStage) {
  RunResult a = run(config());
  RunResult b = run(config({"stages.scale.factor=2"}));
  EXPECT_TRUE(b.stages[0].cached);   // load untouched
  EXPECT_FALSE(b.stages[1].cached);  // scale recomputed
  EXPECT_EQ(b.stages[0].key, a.stages[0].key);
  EXPECT_NE(b.stages[1].key, a.stages[1].key);
  EXPECT_EQ(entries("load").size(), 1u);
  EXPECT_EQ(entries("scale").size(), 2u);

  // Changing an early option invalidates it and everything after it.
  RunResult c = run(config({"stages.load.degenerate_area_relative=1e-11", "stages.scale.factor=2"}));
  EXPECT_FALSE(c.stages[0].cached);
  EXPECT_FALSE(c.stages[1].cached);
  EXPECT_NE(c.stages[1].key, b.stages[1].key);  // the input key changed
  EXPECT_EQ(entries("load").size(), 2u);

  // Changing the input file's content changes load's key even at the same path.
  std::string copy = dir / "copy.obj";
  tu::spit(copy, tu::slurp(tu::spot_path()));
  pipeline::ConfigOverrides o;
  o.input = copy;
  Json raw = {{"version", 1}, {"output", "out.obj"}, {"cache", {{"dir", "cache"}}}};
  Config cc = pipeline::resolve_config(raw, dir.path(), "test", registry, o);
  RunResult same = run(cc);
  EXPECT_TRUE(same.stages[0].cached);  // same content, different path: same key
  tu::spit(copy, tu::slurp(tu::spot_path()) + "# a comment changes the bytes\n");
  RunResult changed = run(cc);
  EXPECT_FALSE(changed.stages[0].cached);
}

TEST_F(CacheTest, CorruptEntriesAreDetectedAndRecomputed) {
  RunResult a = run(config());
  std::string out_a = tu::slurp(dir / "out.obj");
  std::string bin = a.stages[0].cache_dir + "/mesh.bin";
  // Flip one byte of the cached mesh: same size, wrong SHA-256.
  std::string bytes = tu::slurp(bin);
  bytes[bytes.size() / 2] ^= 0x5a;
  tu::spit(bin, bytes);
  pipeline::ArtifactCache cache(dir / "cache");
  auto probe = cache.probe("load", a.stages[0].key);
  EXPECT_EQ(probe.state, pipeline::ArtifactCache::State::corrupt);
  EXPECT_EQ(probe.reason, "file mesh.bin does not match its SHA-256");

  RunResult b = run(config());
  EXPECT_FALSE(b.stages[0].cached);
  EXPECT_NE(b.stages[0].note.find("corrupt cache entry (file mesh.bin does not match its SHA-256)"), std::string::npos);
  EXPECT_TRUE(b.stages[1].cached);  // its own entry is fine: keys do not depend on bytes
  EXPECT_EQ(cache.probe("load", a.stages[0].key).state, pipeline::ArtifactCache::State::valid);
  EXPECT_EQ(tu::slurp(dir / "out.obj"), out_a);

  // A missing manifest (partial entry) and a truncated file are recomputed too.
  fs::remove(a.stages[1].cache_dir + "/manifest.json");
  EXPECT_EQ(cache.probe("scale", a.stages[1].key).reason, "manifest.json missing");
  std::string bin2 = a.stages[0].cache_dir + "/mesh.bin";
  tu::spit(bin2, tu::slurp(bin2).substr(0, 100));
  EXPECT_EQ(cache.probe("load", a.stages[0].key).reason, "file mesh.bin has the wrong size");
  RunResult c = run(config());
  EXPECT_FALSE(c.stages[0].cached);
  EXPECT_FALSE(c.stages[1].cached);
  EXPECT_EQ(tu::slurp(dir / "out.obj"), out_a);
  EXPECT_EQ(entries("load"), std::vector<std::string>{a.stages[0].key});  // no leftovers (.tmp / .trash)
  EXPECT_EQ(entries("scale"), std::vector<std::string>{a.stages[1].key});
}

TEST_F(CacheTest, ForceUntilAndNoCache) {
  int runs0 = tu::scale_stage_runs();
  run(config());
  RunOptions force;
  force.force = {"scale"};
  RunResult f = run(config(), force);
  EXPECT_TRUE(f.stages[0].cached);
  EXPECT_FALSE(f.stages[1].cached);
  EXPECT_EQ(tu::scale_stage_runs(), runs0 + 2);
  EXPECT_EQ(entries("scale").size(), 1u);  // replaced in place

  fs::remove(dir / "out.obj");
  RunOptions until;
  until.until = "load";
  RunResult u = run(config(), until);
  EXPECT_EQ(u.stages.size(), 1u);
  EXPECT_FALSE(u.output_written);
  EXPECT_FALSE(fs::exists(dir / "out.obj"));

  RunOptions bad;
  bad.until = "scal";
  try {
    run(config(), bad);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::usage);
    EXPECT_NE(std::string(e.what()).find("did you mean 'scale'"), std::string::npos);
  }

  tu::ScratchDir other;
  pipeline::ConfigOverrides o;
  o.no_cache = true;
  Json raw = {{"version", 1}, {"input", tu::spot_path()}, {"output", "o.obj"}, {"cache", {{"dir", "c"}}}};
  Config nc = pipeline::resolve_config(raw, other.path(), "test", registry, o);
  RunResult n = run(nc);
  EXPECT_FALSE(n.stages[0].cached);
  EXPECT_TRUE(n.stages[0].cache_dir.empty());
  EXPECT_TRUE(fs::exists(other / "o.obj"));
  EXPECT_FALSE(fs::exists(other / "c"));  // nothing written
}

TEST_F(CacheTest, FailingStageReportsItsNameAndCode) {
  try {
    run(config({"stages.scale.fail=true"}));
    FAIL();
  } catch (const pipeline::StageError& e) {
    EXPECT_EQ(e.stage(), "scale");
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_EQ(std::string(e.what()), "scale failed on purpose");
  }
  EXPECT_EQ(entries("load").size(), 1u);  // the stage before it was cached
  EXPECT_TRUE(entries("scale").empty());
}

TEST_F(CacheTest, OutputIsInUserUnitsAndDeterministic) {
  run(config({}, "a.obj"));
  tu::ScratchDir other;
  pipeline::ConfigOverrides o;
  o.no_cache = true;
  Json raw = {{"version", 1}, {"input", tu::spot_path()}, {"output", "b.obj"}};
  pipeline::run_pipeline(pipeline::resolve_config(raw, other.path(), "test", registry, o), registry, {});
  std::string a = tu::slurp(dir / "a.obj");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, tu::slurp(other / "b.obj"));  // cached run vs uncached run: byte-identical

  core::Mesh in = core::read_mesh(tu::spot_path());
  core::Mesh out = core::read_mesh(dir / "a.obj");
  ASSERT_EQ(out.num_vertices(), in.num_vertices());
  ASSERT_EQ(out.num_faces(), in.num_faces());
  EXPECT_EQ(out.triangles, in.triangles);
  EXPECT_LT((out.vertices - in.vertices).cwiseAbs().maxCoeff(), 1e-12);  // inverse transform applied

  // PLY output by extension.
  run(config({}, "c.ply"));
  core::Mesh ply = core::read_mesh(dir / "c.ply");
  EXPECT_EQ(ply.num_faces(), in.num_faces());
}

TEST_F(CacheTest, MeshArtifactFileRoundTripsExactly) {
  pipeline::MeshArtifact m;
  m.mesh.vertices.resize(3, 3);
  m.mesh.vertices << 0.1, 0.2, 0.3, 1.0 / 3.0, -2.5, 1e-300, 7, 8, 9;
  m.mesh.triangles.resize(1, 3);
  m.mesh.triangles << 0, 1, 2;
  m.transform.translation = core::Vec3(1, 2, 3);
  m.transform.scale = 0.7;
  pipeline::write_mesh_artifact_file(dir / "m.bin", m);
  EXPECT_EQ(fs::file_size(dir / "m.bin"), 64u + 9 * 8 + 3 * 4);
  pipeline::MeshArtifact r = pipeline::read_mesh_artifact_file(dir / "m.bin");
  EXPECT_EQ(r.mesh.vertices, m.mesh.vertices);
  EXPECT_EQ(r.mesh.triangles, m.mesh.triangles);
  EXPECT_EQ(r.transform.translation, m.transform.translation);
  EXPECT_EQ(r.transform.scale, m.transform.scale);
  std::string bytes = tu::slurp(dir / "m.bin");
  tu::spit(dir / "bad.bin", bytes.substr(0, bytes.size() - 4));
  EXPECT_THROW(pipeline::read_mesh_artifact_file(dir / "bad.bin"), core::Error);
  bytes[bytes.size() - 4] = 9;  // vertex id 9 of 3
  tu::spit(dir / "bad2.bin", bytes);
  EXPECT_THROW(pipeline::read_mesh_artifact_file(dir / "bad2.bin"), core::Error);
}

// Several processes compute the same entries at once: every process succeeds, every entry ends up
// valid, no temporary folder is left behind, and all outputs are identical.
TEST_F(CacheTest, ConcurrentProcessesShareTheCacheSafely) {
  const int kProcesses = 3;
  for (int round = 0; round < 3; ++round) {
    std::string factor = "stages.scale.factor=" + std::to_string(round + 1);
    std::string load_opt = "stages.load.degenerate_area_relative=" + std::to_string(round + 1) + "e-13";
    int gate[2];
    ASSERT_EQ(pipe(gate), 0);
    std::vector<pid_t> children;
    for (int p = 0; p < kProcesses; ++p) {
      std::string out = "out_" + std::to_string(round) + "_" + std::to_string(p) + ".obj";
      Config c = config({factor, load_opt}, out);
      pid_t pid = fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        close(gate[1]);
        char ch;
        (void)!read(gate[0], &ch, 1);  // wait until the parent opens the gate
        int status = 0;
        try {
          pipeline::run_pipeline(c, registry, {});
        } catch (...) {
          status = 1;
        }
        _exit(status);
      }
      children.push_back(pid);
    }
    close(gate[0]);
    close(gate[1]);  // EOF releases all children at once
    for (pid_t pid : children) {
      int status = 0;
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    std::string first = tu::slurp(dir / ("out_" + std::to_string(round) + "_0.obj"));
    ASSERT_FALSE(first.empty());
    for (int p = 1; p < kProcesses; ++p) {
      EXPECT_EQ(tu::slurp(dir / ("out_" + std::to_string(round) + "_" + std::to_string(p) + ".obj")), first);
    }
  }
  pipeline::ArtifactCache cache(dir / "cache");
  for (const char* stage : {"load", "scale"}) {
    auto names = entries(stage);
    EXPECT_EQ(names.size(), 3u) << stage;
    for (const auto& key : names) {
      EXPECT_NE(key[0], '.') << "leftover temporary folder " << key;
      EXPECT_EQ(cache.probe(stage, key).state, pipeline::ArtifactCache::State::valid) << stage << "/" << key;
    }
  }
  // A later run finds everything cached.
  RunResult r = run(config({"stages.scale.factor=2", "stages.load.degenerate_area_relative=2e-13"}));
  EXPECT_TRUE(r.stages[0].cached);
  EXPECT_TRUE(r.stages[1].cached);
}

TEST_F(CacheTest, StoreKeepsTheExistingValidEntry) {
  pipeline::ArtifactCache cache(dir / "c");
  std::string key(64, 'a');
  auto writer = [](const std::string& text) {
    return [text](const std::string& d) {
      tu::spit(d + "/f.txt", text);
      return std::vector<std::string>{"f.txt"};
    };
  };
  cache.store("s", key, Json::object(), writer("first"), false);
  Json m = cache.store("s", key, Json::object(), writer("second"), false);  // loses the race
  EXPECT_EQ(tu::slurp(cache.entry_dir("s", key) + "/f.txt"), "first");
  EXPECT_EQ(m["files"]["f.txt"]["bytes"], 5u);
  cache.store("s", key, Json::object(), writer("third"), true);  // replace (--force)
  EXPECT_EQ(tu::slurp(cache.entry_dir("s", key) + "/f.txt"), "third");
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir / "c/s")) n += e.path().filename().string()[0] == '.';
  EXPECT_EQ(n, 0);

  // Leftovers of a killed process: an old temporary folder is removed, a fresh one (maybe another
  // process at work) is kept.
  fs::create_directories(dir / "c/s/.tmp-old-1");
  fs::create_directories(dir / "c/s/.tmp-new-2");
  fs::last_write_time(dir / "c/s/.tmp-old-1", fs::file_time_type::clock::now() - std::chrono::hours(2));
  cache.store("s", std::string(64, 'b'), Json::object(), writer("x"), false);
  EXPECT_FALSE(fs::exists(dir / "c/s/.tmp-old-1"));
  EXPECT_TRUE(fs::exists(dir / "c/s/.tmp-new-2"));
}

}  // namespace
