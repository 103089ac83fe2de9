// The runner's retry of a failed rsp stage (rsp.retry_with_sliver_flips, pipeline/runner.cpp):
// features runs again with refine_flip_slivers = true, then the stages after it, once. Checked on
// stand-in stages named features and rsp (the real solve takes minutes to fail on cheburashka).
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "pipeline/config.h"
#include "pipeline/load_adapter.h"
#include "pipeline/mesh_artifact.h"
#include "pipeline/runner.h"
#include "pipeline_test_util.h"

namespace {
namespace core = rsp::core;
namespace pipeline = rsp::pipeline;
namespace tu = rsp::testing;
using pipeline::Config;
using pipeline::Json;

struct FakeFeaturesOptions {
  bool refine_flip_slivers = false;
};
struct FakeRspOptions {
  bool retry_with_sliver_flips = true;
  bool fail_always = false;  // fail even when the features ran with the flips
};

constexpr int kFailingRspMilliseconds = 20;  // how long the stand-in rsp works before it fails

// What the stand-in stages saw, in call order.
std::vector<bool>& features_calls() {
  static std::vector<bool> calls;
  return calls;
}
std::vector<bool>& rsp_calls() {
  static std::vector<bool> calls;
  return calls;
}

const pipeline::OptionTable<FakeFeaturesOptions>& features_table() {
  static const auto t = pipeline::OptionTable<FakeFeaturesOptions>("features")
                            .boolean("refine_flip_slivers", &FakeFeaturesOptions::refine_flip_slivers, "Flips.");
  return t;
}
const pipeline::OptionTable<FakeRspOptions>& rsp_table() {
  static const auto t = pipeline::OptionTable<FakeRspOptions>("rsp")
                            .boolean("retry_with_sliver_flips", &FakeRspOptions::retry_with_sliver_flips, "Retry.")
                            .boolean("fail_always", &FakeRspOptions::fail_always, "Fail always.");
  return t;
}

// features: passes the mesh on and marks it (scale x2) when the flips are on, so rsp can tell.
void register_fake_features(pipeline::StageRegistry& registry) {
  pipeline::StageDef s;
  s.name = "features";
  s.version = 1;
  s.options = &features_table();
  s.inputs = {"load"};
  s.output = pipeline::kMeshArtifactType;
  s.doc = "Test stand-in.";
  s.run = [](pipeline::StageContext& ctx) -> pipeline::ArtifactPtr {
    const FakeFeaturesOptions o = features_table().to_struct(ctx.options);
    features_calls().push_back(o.refine_flip_slivers);
    pipeline::MeshArtifact m = pipeline::artifact_value<pipeline::MeshArtifact>(ctx.inputs.at(0), "load");
    if (o.refine_flip_slivers) m.transform.scale *= 2.0;
    ctx.summary = {{"flips", o.refine_flip_slivers}};
    return pipeline::make_artifact(std::move(m));
  };
  registry.add_stage(std::move(s));
}

// rsp: fails with stage_failed unless features marked its mesh (scale x2 against load's), or always.
void register_fake_rsp(pipeline::StageRegistry& registry) {
  pipeline::StageDef s;
  s.name = "rsp";
  s.version = 1;
  s.options = &rsp_table();
  s.inputs = {"load", "features"};
  s.output = pipeline::kMeshArtifactType;
  s.doc = "Test stand-in.";
  s.run = [](pipeline::StageContext& ctx) -> pipeline::ArtifactPtr {
    const FakeRspOptions o = rsp_table().to_struct(ctx.options);
    const auto& loaded = pipeline::artifact_value<pipeline::MeshArtifact>(ctx.inputs.at(0), "load");
    pipeline::MeshArtifact m = pipeline::artifact_value<pipeline::MeshArtifact>(ctx.inputs.at(1), "features");
    const bool flipped = m.transform.scale > 1.5 * loaded.transform.scale;
    rsp_calls().push_back(flipped);
    if (o.fail_always || !flipped) {
      std::this_thread::sleep_for(std::chrono::milliseconds(kFailingRspMilliseconds));  // a measurable attempt
      throw core::Error(core::ErrorCode::stage_failed, "rsp: stand-in stall");
    }
    m.transform = loaded.transform;
    return pipeline::make_artifact(std::move(m));
  };
  registry.add_stage(std::move(s));
}

class RspRetryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    core::set_log_level(core::LogLevel::quiet);
    features_calls().clear();
    rsp_calls().clear();
    pipeline::register_load_stage(registry);
    register_fake_features(registry);
    register_fake_rsp(registry);
  }
  void TearDown() override { core::set_log_level(core::LogLevel::info); }
  Config config(const std::vector<std::string>& sets) {
    pipeline::ConfigOverrides o;
    o.set = sets;
    Json raw = {{"version", 1}, {"input", tu::spot_path()}, {"output", "out.obj"}, {"cache", {{"dir", "cache"}}}};
    return pipeline::resolve_config(raw, dir.path(), "test", registry, o);
  }
  pipeline::StageRegistry registry;
  tu::ScratchDir dir;
};

TEST_F(RspRetryTest, FailedRspRunsFeaturesAgainWithTheFlipsAndSucceeds) {
  pipeline::RunResult r = pipeline::run_pipeline(config({}), registry, {});
  EXPECT_EQ(features_calls(), (std::vector<bool>{false, true}));
  EXPECT_EQ(rsp_calls(), (std::vector<bool>{false, true}));
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_NE(r.stages[1].note.find("refine_flip_slivers = true after rsp failed"), std::string::npos)
      << r.stages[1].note;
  EXPECT_NE(r.stages[1].note.find("stand-in stall"), std::string::npos);
  EXPECT_EQ(r.stages[1].summary["flips"], true);
  EXPECT_NE(r.stages[2].note.find("second attempt"), std::string::npos) << r.stages[2].note;
  EXPECT_EQ(r.stages[2].note.find("after 0.00 s"), std::string::npos) << r.stages[2].note;
  // The failed first attempt's compute time is kept beside the retry's (stage tables, rsp-bench rows).
  EXPECT_GE(r.stages[2].failed_attempt_seconds, 0.9 * kFailingRspMilliseconds / 1000.0);
  EXPECT_GT(r.stages[1].failed_attempt_seconds, 0.0);
  EXPECT_EQ(r.stages[0].failed_attempt_seconds, 0.0);  // load ran once
  EXPECT_TRUE(r.output_written);
  // Failures are not cached, the retry's artifacts are: a second run recomputes the failing first
  // rsp attempt only and serves features (both) and the second rsp from the cache.
  features_calls().clear();
  rsp_calls().clear();
  pipeline::RunResult again = pipeline::run_pipeline(config({}), registry, {});
  EXPECT_TRUE(features_calls().empty());
  EXPECT_EQ(rsp_calls(), (std::vector<bool>{false}));
  EXPECT_TRUE(again.stages[1].cached);
  EXPECT_TRUE(again.stages[2].cached);
}

TEST_F(RspRetryTest, NoRetryWhenTheOptionIsOff) {
  try {
    pipeline::run_pipeline(config({"stages.rsp.retry_with_sliver_flips=false"}), registry, {});
    FAIL() << "expected a stage error";
  } catch (const pipeline::StageError& e) {
    EXPECT_EQ(e.stage(), "rsp");
    EXPECT_EQ(std::string(e.what()).find("after a retry"), std::string::npos) << e.what();
  }
  EXPECT_EQ(features_calls(), (std::vector<bool>{false}));
  EXPECT_EQ(rsp_calls(), (std::vector<bool>{false}));
}

TEST_F(RspRetryTest, NoRetryWhenTheFlipsWereAlreadyOn) {
  pipeline::run_pipeline(config({"stages.features.refine_flip_slivers=true"}), registry, {});
  EXPECT_EQ(features_calls(), (std::vector<bool>{true}));
  EXPECT_EQ(rsp_calls(), (std::vector<bool>{true}));
}

TEST_F(RspRetryTest, SecondFailureNamesBothAttempts) {
  try {
    pipeline::run_pipeline(config({"stages.rsp.fail_always=true"}), registry, {});
    FAIL() << "expected a stage error";
  } catch (const pipeline::StageError& e) {
    EXPECT_EQ(e.stage(), "rsp");
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("after a retry with features.refine_flip_slivers = true"), std::string::npos) << msg;
    EXPECT_NE(msg.find("first attempt: rsp: stand-in stall"), std::string::npos) << msg;
  }
  EXPECT_EQ(features_calls(), (std::vector<bool>{false, true}));
  EXPECT_EQ(rsp_calls(), (std::vector<bool>{false, true}));
}

}  // namespace
