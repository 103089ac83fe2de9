// The product stages features and frame_field in the pipeline: artifact codecs (bit-exact round
// trips, strict reading), option tables, partial re-runs through the cache, --until, debug OBJs,
// the output of the pipeline (refined mesh of `features` in user units) and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "pipeline/cache.h"
#include "pipeline/config.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/features_adapter.h"
#include "pipeline/frame_field_adapter.h"
#include "pipeline/frame_field_artifact.h"
#include "pipeline/load_adapter.h"
#include "pipeline/product.h"
#include "pipeline/runner.h"
#include "pipeline_test_util.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"

namespace {
namespace core = rsp::core;
namespace pipeline = rsp::pipeline;
namespace stages = rsp::stages;
namespace tu = rsp::testing;
using pipeline::Config;
using pipeline::Json;
using pipeline::RunOptions;
using pipeline::RunResult;
namespace fs = std::filesystem;

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
template <class M>
bool same_bits_matrix(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * a.size()) == 0;
}

int count_prefix(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.rfind(prefix, 0) == 0;
  return n;
}

// A cube in "user units" (not area 1, not centred), so normalization and its inverse matter.
core::Mesh user_cube(int n) {
  core::Mesh m = core::make_cube(n);
  for (int v = 0; v < m.num_vertices(); ++v) {
    m.vertices.row(v) = (2.5 * m.vertices.row(v).transpose() + core::Vec3(1.0, -2.0, 3.0)).transpose();
  }
  return m;
}

pipeline::FeatureMeshArtifact cube_feature_artifact() {
  core::Mesh m = core::make_cube(3);
  pipeline::FeatureMeshArtifact a;
  a.transform = core::normalize_area(m);
  a.features = stages::detect_features(m);
  return a;
}

void expect_io_error(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing: " << fragment;
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::io) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Codecs

TEST(FeatureMeshArtifact, RoundTripsBitExactly) {
  tu::ScratchDir dir;
  pipeline::FeatureMeshArtifact a = cube_feature_artifact();
  const stages::FeatureMesh& fm = a.features;
  ASSERT_EQ(fm.feature_corners.size(), 8u);  // the cube's corners
  ASSERT_GT(fm.num_curves, 0);
  ASSERT_GT(fm.mesh.num_vertices(), fm.num_input_vertices);  // refinement added vertices
  pipeline::write_feature_mesh_artifact_file(dir / "f.bin", a);
  const std::size_t nv = fm.mesh.num_vertices(), nf = fm.mesh.num_faces(), ne = fm.edge_constrained.size();
  EXPECT_EQ(fs::file_size(dir / "f.bin"), 16 + 32 + 8 + nv * 24 + 8 + nf * 12 + 3 * 8 + ne * (1 + 1 + 4) + 8 +
                                              fm.feature_corners.size() * 4 + 8);
  pipeline::FeatureMeshArtifact r = pipeline::read_feature_mesh_artifact_file(dir / "f.bin");
  EXPECT_TRUE(same_bits_matrix(r.features.mesh.vertices, fm.mesh.vertices));
  EXPECT_TRUE(same_bits_matrix(r.features.mesh.triangles, fm.mesh.triangles));
  EXPECT_EQ(r.features.edge_constrained, fm.edge_constrained);
  EXPECT_EQ(r.features.edge_boundary, fm.edge_boundary);
  EXPECT_EQ(r.features.edge_curve, fm.edge_curve);
  EXPECT_EQ(r.features.feature_corners, fm.feature_corners);
  EXPECT_EQ(r.features.num_curves, fm.num_curves);
  EXPECT_EQ(r.features.num_input_vertices, fm.num_input_vertices);
  EXPECT_EQ(std::memcmp(r.transform.translation.data(), a.transform.translation.data(), 24), 0);
  EXPECT_EQ(std::memcmp(&r.transform.scale, &a.transform.scale, 8), 0);
  // Writing what was read gives the same bytes.
  pipeline::write_feature_mesh_artifact_file(dir / "g.bin", r);
  EXPECT_EQ(tu::slurp(dir / "g.bin"), tu::slurp(dir / "f.bin"));
}

TEST(FeatureMeshArtifact, MalformedFilesThrowIo) {
  tu::ScratchDir dir;
  pipeline::write_feature_mesh_artifact_file(dir / "f.bin", cube_feature_artifact());
  const std::string bytes = tu::slurp(dir / "f.bin");
  // Every truncation is detected (checked on a spread of lengths, including inside the header).
  for (std::size_t len : {std::size_t(0), std::size_t(7), std::size_t(15), std::size_t(40), bytes.size() / 3,
                          bytes.size() / 2, bytes.size() - 9, bytes.size() - 1}) {
    tu::spit(dir / "t.bin", bytes.substr(0, len));
    EXPECT_THROW(pipeline::read_feature_mesh_artifact_file(dir / "t.bin"), core::Error) << len;
  }
  tu::spit(dir / "t.bin", bytes + "x");
  expect_io_error([&] { pipeline::read_feature_mesh_artifact_file(dir / "t.bin"); }, "1 trailing bytes");
  std::string magic = bytes;
  magic[3] = 'X';
  tu::spit(dir / "t.bin", magic);
  expect_io_error([&] { pipeline::read_feature_mesh_artifact_file(dir / "t.bin"); }, "bad header");
  std::string version = bytes;
  version[8] = 2;
  tu::spit(dir / "t.bin", version);
  expect_io_error([&] { pipeline::read_feature_mesh_artifact_file(dir / "t.bin"); }, "unknown format version 2");
  expect_io_error([&] { pipeline::read_feature_mesh_artifact_file(dir / "none.bin"); }, "cannot open");
  // A flag byte other than 0/1: the first edge_constrained byte follows positions and triangles.
  pipeline::FeatureMeshArtifact a = cube_feature_artifact();
  const std::size_t flag_at = 16 + 32 + 8 + a.features.mesh.num_vertices() * 24 + 8 + a.features.mesh.num_faces() * 12 + 8;
  std::string flag = bytes;
  flag[flag_at] = 2;
  tu::spit(dir / "t.bin", flag);
  expect_io_error([&] { pipeline::read_feature_mesh_artifact_file(dir / "t.bin"); }, "edge_constrained holds a value");
  // A triangle naming a vertex that does not exist.
  std::string tri = bytes;
  const std::int32_t big = 1 << 30;
  std::memcpy(&tri[16 + 32 + 8 + a.features.mesh.num_vertices() * 24 + 8], &big, 4);
  tu::spit(dir / "t.bin", tri);
  expect_io_error([&] { pipeline::read_feature_mesh_artifact_file(dir / "t.bin"); }, "vertex id out of range");
}

stages::FrameField cube_frame_field() {
  stages::FrameField f = stages::compute_frame_field(cube_feature_artifact().features);
  // Not filled in smooth mode: give it values so that the round trip covers it.
  f.vertex_curvature_aspect.resize(f.vertex_index.size());
  for (std::size_t v = 0; v < f.vertex_curvature_aspect.size(); ++v) f.vertex_curvature_aspect[v] = std::sin(0.1 * v) / 3;
  return f;
}

TEST(FrameFieldArtifact, RoundTripsBitExactly) {
  tu::ScratchDir dir;
  const stages::FrameField f = cube_frame_field();
  ASSERT_FALSE(f.cones.empty());
  ASSERT_FALSE(f.face_angle.empty());
  pipeline::write_frame_field_artifact_file(dir / "ff.bin", f);
  const stages::FrameField r = pipeline::read_frame_field_artifact_file(dir / "ff.bin");
  EXPECT_TRUE(same_bits(r.face_angle, f.face_angle));
  EXPECT_EQ(r.edge_jump, f.edge_jump);
  EXPECT_TRUE(same_bits(r.edge_omega0, f.edge_omega0));
  EXPECT_EQ(r.edge_in_tree, f.edge_in_tree);
  EXPECT_EQ(r.corner_sign, f.corner_sign);
  EXPECT_TRUE(same_bits(r.vertex_index, f.vertex_index));
  EXPECT_EQ(r.vertex_odd_cone, f.vertex_odd_cone);
  EXPECT_EQ(r.cones, f.cones);
  EXPECT_EQ(r.face_fixed, f.face_fixed);
  EXPECT_EQ(r.boundary_cones, f.boundary_cones);
  EXPECT_EQ(r.seed_face, f.seed_face);
  EXPECT_TRUE(same_bits(r.vertex_curvature_aspect, f.vertex_curvature_aspect));
  pipeline::write_frame_field_artifact_file(dir / "again.bin", r);
  EXPECT_EQ(tu::slurp(dir / "again.bin"), tu::slurp(dir / "ff.bin"));

  // Through the codec, as the cache stores it (no debug mesh: one file).
  const pipeline::ArtifactCodec codec = pipeline::frame_field_artifact_codec();
  fs::create_directories(dir / "entry");
  auto files = codec.save(pipeline::ArtifactOf<pipeline::FrameFieldArtifact>({f, nullptr}), dir / "entry");
  EXPECT_EQ(files, std::vector<std::string>{"frame_field.bin"});
  const pipeline::ArtifactPtr loaded = codec.load(dir / "entry");
  const auto& back = pipeline::artifact_value<pipeline::FrameFieldArtifact>(loaded, "ff");
  EXPECT_TRUE(same_bits(back.field.face_angle, f.face_angle));
  EXPECT_EQ(back.debug_mesh, nullptr);
  EXPECT_FALSE(static_cast<bool>(codec.write_output));  // not a mesh
}

TEST(FrameFieldArtifact, MalformedFilesThrowIo) {
  tu::ScratchDir dir;
  stages::FrameField f = cube_frame_field();
  pipeline::write_frame_field_artifact_file(dir / "ff.bin", f);
  const std::string bytes = tu::slurp(dir / "ff.bin");
  for (std::size_t len : {std::size_t(0), std::size_t(12), std::size_t(23), bytes.size() / 4, bytes.size() / 2,
                          bytes.size() - 5, bytes.size() - 1}) {
    tu::spit(dir / "t.bin", bytes.substr(0, len));
    EXPECT_THROW(pipeline::read_frame_field_artifact_file(dir / "t.bin"), core::Error) << len;
  }
  auto rejects = [&](stages::FrameField bad, const std::string& fragment) {
    pipeline::write_frame_field_artifact_file(dir / "bad.bin", bad);
    expect_io_error([&] { pipeline::read_frame_field_artifact_file(dir / "bad.bin"); }, fragment);
  };
  stages::FrameField b = f;
  b.corner_sign[4] = 0;
  rejects(b, "corner_sign not +1 or -1");
  b = f;
  b.edge_jump[0] = 3;
  rejects(b, "edge_jump outside -2..2");
  b = f;
  b.corner_sign.pop_back();
  rejects(b, "corner_sign has the wrong length");
  b = f;
  std::reverse(b.cones.begin(), b.cones.end());
  rejects(b, "cones not strictly ascending");
  b = f;
  b.cones.push_back(int(f.vertex_index.size()));
  rejects(b, "cones vertex out of range");
  b = f;
  b.seed_face = int(f.face_angle.size());
  rejects(b, "seed_face out of range");
  b = f;
  b.edge_in_tree[1] = 7;
  rejects(b, "edge_in_tree holds a value other than 0 or 1");
}

// ---------------------------------------------------------------------------------------------
// Option tables

class StagesConfigTest : public ::testing::Test {
 protected:
  pipeline::StageRegistry registry = pipeline::product_registry();
  tu::ScratchDir dir;

  Config load(const std::string& text, const std::vector<std::string>& sets = {}) {
    tu::spit(dir / "c.json", text);
    pipeline::ConfigOverrides o;
    o.set = sets;
    return pipeline::load_config(dir / "c.json", registry, o);
  }
  std::string error(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
      load(text, sets);
    } catch (const core::Error& e) {
      EXPECT_EQ(e.code(), core::ErrorCode::bad_config) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error for " << text;
    return "";
  }
};

TEST_F(StagesConfigTest, TablesCoverEveryOptionWithDefaults) {
  EXPECT_EQ(registry.stage_names(), (std::vector<std::string>{"load", "features", "frame_field", "rsp", "cut",
                                                               "integrate", "quantize", "extract"}));
  Config c = load(R"({"version": 1})");
  const Json& fo = c.stage_options("features");
  EXPECT_EQ(fo.size(), pipeline::features_options_table().specs().size());
  EXPECT_DOUBLE_EQ(fo["sharp_angle_deg"].get<double>(), stages::FeaturesOptions{}.sharp_angle_deg);
  EXPECT_EQ(fo["user_feature_edges"], Json::array());
  EXPECT_EQ(fo["feature_edges_file"], "");  // optional path: empty means none
  EXPECT_EQ(fo["write_debug_obj"], false);
  const Json& ff = c.stage_options("frame_field");
  EXPECT_EQ(ff["mode"], "smooth");
  EXPECT_EQ(ff["max_power_iterations"], stages::FrameFieldOptions{}.max_power_iterations);
  EXPECT_EQ(ff["cones"], Json::array());
  // The struct read back equals the default struct, field by field.
  const auto fs_opts = pipeline::features_options_table().to_struct(fo);
  const stages::FeaturesOptions fd;
  EXPECT_EQ(fs_opts.corner_turn_angle_deg, fd.corner_turn_angle_deg);
  EXPECT_EQ(fs_opts.min_feature_length, fd.min_feature_length);
  EXPECT_EQ(fs_opts.refine, fd.refine);
  const auto ff_opts = pipeline::frame_field_options_table().to_struct(ff);
  const stages::FrameFieldOptions fdd;
  EXPECT_EQ(ff_opts.mode, fdd.mode);
  EXPECT_EQ(ff_opts.power_tolerance, fdd.power_tolerance);
  EXPECT_EQ(ff_opts.max_curvature_aspect, fdd.max_curvature_aspect);
  EXPECT_EQ(ff_opts.seed_face, fdd.seed_face);
}

TEST_F(StagesConfigTest, UnknownKeysTypesRangesAndEnumsAreErrors) {
  std::string u = error(R"({"version": 1, "stages": {"features": {"sharp_angle_dge": 30}}})");
  EXPECT_NE(u.find("stages.features.sharp_angle_dge: unknown key 'sharp_angle_dge' (did you mean 'sharp_angle_deg'?)"),
            std::string::npos) << u;
  std::string t = error(R"({"version": 1, "stages": {"features": {"refine": "yes"}}})");
  EXPECT_NE(t.find("stages.features.refine: expected a boolean (true or false), got string \"yes\""),
            std::string::npos) << t;
  std::string r = error(R"({"version": 1, "stages": {"features": {"sharp_angle_deg": 200}}})");
  EXPECT_NE(r.find("stages.features.sharp_angle_deg: value 200 is out of range (must be [0, 180])"),
            std::string::npos) << r;
  std::string n = error(R"({"version": 1, "stages": {"features": {"max_feature_noise": 1.5}}})");
  EXPECT_NE(n.find("stages.features.max_feature_noise: value 1.5 is out of range (must be [0, 1])"),
            std::string::npos) << n;
  std::string e = error(R"({"version": 1, "stages": {"frame_field": {"mode": "smoth"}}})");
  EXPECT_NE(e.find("stages.frame_field.mode: invalid value \"smoth\" (choices: smooth, curvature, prescribed_cones); "
                   "did you mean \"smooth\"?"),
            std::string::npos) << e;
  std::string i = error(R"({"version": 1, "stages": {"frame_field": {"max_power_iterations": 0}}})");
  EXPECT_NE(i.find("stages.frame_field.max_power_iterations: value 0 is out of range (must be [1, 100000])"),
            std::string::npos) << i;
  std::string p = error(R"({"version": 1, "stages": {"frame_field": {"power_tolerance": 0}}})");
  EXPECT_NE(p.find("must be (0, 1]"), std::string::npos) << p;
  std::string uf = error(R"({"version": 1, "stages": {"frame_field": {"write_debug_ob": true}}})");
  EXPECT_NE(uf.find("did you mean 'write_debug_obj'"), std::string::npos) << uf;
}

TEST_F(StagesConfigTest, IntegerPairsAndOptionalPath) {
  Config c = load(R"({"version": 1, "stages": {"features": {"user_feature_edges": [[0, 1], [1, 2.0]],
                                                   "feature_edges_file": "edges/extra.txt"},
                                      "frame_field": {"cones": [[5, -1], [7, 1]]}}})");
  EXPECT_EQ(c.stage_options("features")["user_feature_edges"], Json::parse("[[0, 1], [1, 2]]"));  // 2.0 -> 2
  auto fo = pipeline::features_options_table().to_struct(c.stage_options("features"));
  ASSERT_EQ(fo.user_feature_edges.size(), 2u);
  EXPECT_EQ(fo.user_feature_edges[1][0], 1);
  EXPECT_EQ(fo.user_feature_edges[1][1], 2);
  EXPECT_EQ(fs::path(fo.feature_edges_file), fs::path(dir.path()) / "edges/extra.txt");  // config-relative
  auto ff = pipeline::frame_field_options_table().to_struct(c.stage_options("frame_field"));
  ASSERT_EQ(ff.cones.size(), 2u);
  EXPECT_EQ(ff.cones[0][1], -1);

  std::string a = error(R"({"version": 1, "stages": {"features": {"user_feature_edges": [[0]]}}})");
  EXPECT_NE(a.find("stages.features.user_feature_edges[0]: expected a pair [a, b], got array"), std::string::npos) << a;
  std::string neg = error(R"({"version": 1, "stages": {"features": {"user_feature_edges": [[0, 1], [-1, 2]]}}})");
  EXPECT_NE(neg.find("stages.features.user_feature_edges[1]: value -1 is out of range (must be >= 0)"),
            std::string::npos) << neg;
  std::string flt = error(R"({"version": 1, "stages": {"features": {"user_feature_edges": [[0, 1.5]]}}})");
  EXPECT_NE(flt.find("expected 32-bit integers, got number 1.5"), std::string::npos) << flt;
  std::string obj = error(R"({"version": 1, "stages": {"features": {"user_feature_edges": {"a": 1}}}})");
  EXPECT_NE(obj.find("stages.features.user_feature_edges: expected an array of [a, b] integer pairs, got object"),
            std::string::npos) << obj;
  // --set types the value by the table: JSON text for pairs.
  Config s = load(R"({"version": 1})", {"stages.features.user_feature_edges=[[3,4]]", "stages.frame_field.mode=curvature"});
  EXPECT_EQ(s.stage_options("features")["user_feature_edges"], Json::parse("[[3,4]]"));
  EXPECT_EQ(s.stage_options("frame_field")["mode"], "curvature");
  std::string bad = error(R"({"version": 1})", {"stages.features.user_feature_edges=3-4"});
  EXPECT_NE(bad.find("expected a JSON array of [a, b] integer pairs"), std::string::npos) << bad;
  // An empty path is fine only where the default is empty ("no file").
  std::string cache = error(R"({"version": 1, "cache": {"dir": ""}})");
  EXPECT_NE(cache.find("cache.dir: path must not be empty"), std::string::npos) << cache;
}

// ---------------------------------------------------------------------------------------------
// Pipeline runs on a small cube (fast: ~200 triangles after refinement), on the first three stages
// of the product (load, features, frame_field): the output is then the refined mesh of `features`,
// the last stage with a mesh. The whole product pipeline is tested in full_pipeline_test.cpp.

pipeline::StageRegistry first_three_stages() {
  pipeline::StageRegistry registry;
  pipeline::register_load_stage(registry);
  pipeline::register_features_stage(registry);
  pipeline::register_frame_field_stage(registry);
  return registry;
}

class StagesPipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry = first_three_stages();
    core::set_log_level(core::LogLevel::quiet);
    input = dir / "cube.obj";
    core::write_obj(input, user_cube(3));
  }
  void TearDown() override { core::set_log_level(core::LogLevel::info); }

  Config config(const std::vector<std::string>& sets = {}, const std::string& output = "out.obj",
                const std::string& cache_dir = "cache") {
    pipeline::ConfigOverrides o;
    o.set = sets;
    Json raw = {{"version", 1}, {"input", input}, {"output", output}, {"cache", {{"dir", cache_dir}}}};
    return pipeline::resolve_config(raw, dir.path(), "test", registry, o);
  }
  RunResult run(const Config& c, RunOptions o = {}) { return pipeline::run_pipeline(c, registry, o); }
  std::vector<bool> cached(const RunResult& r) {
    std::vector<bool> c;
    for (const auto& s : r.stages) c.push_back(s.cached);
    return c;
  }

  pipeline::StageRegistry registry;
  tu::ScratchDir dir;
  std::string input;
};

TEST_F(StagesPipelineTest, FullRunSummariesAndOutputIsTheRefinedMeshInUserUnits) {
  RunResult r = run(config());
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(cached(r), (std::vector<bool>{false, false, false}));
  EXPECT_TRUE(r.output_written);
  EXPECT_EQ(r.output_stage, "features");
  const Json& fs_sum = r.stages[1].summary;
  EXPECT_EQ(fs_sum["sharp_edges"], 12 * 3);  // 12 cube edges of 3 segments
  EXPECT_EQ(fs_sum["corners"], 8);
  EXPECT_EQ(fs_sum["curves"], 12);
  EXPECT_EQ(fs_sum["dropped_curves"], 0);
  EXPECT_EQ(fs_sum["splits"], fs_sum["barycentre_splits"].get<int>() + fs_sum["midpoint_splits"].get<int>());
  EXPECT_GT(fs_sum["splits"].get<int>(), 0);  // the cube corners need splits
  EXPECT_EQ(fs_sum["input_faces"], r.stages[0].summary["faces"]);
  EXPECT_FALSE(fs_sum.contains("debug_obj"));

  const Json& ff_sum = r.stages[2].summary;
  EXPECT_EQ(ff_sum["mode"], "smooth");
  // Poincare-Hopf: the cone indices sum to the Euler characteristic 2 (closed, genus 0).
  double sum = 0.0;
  for (const auto& c : ff_sum["cones"]) sum += c["index"].get<double>();
  for (const auto& c : ff_sum["boundary_cones"]) sum += c["index"].get<double>();
  EXPECT_DOUBLE_EQ(sum, 2.0);
  EXPECT_DOUBLE_EQ(ff_sum["index_sum"].get<double>(), 2.0);
  EXPECT_EQ(ff_sum["num_cones"].get<int>(), int(ff_sum["cones"].size()));
  EXPECT_EQ(ff_sum["num_odd_cones"].get<int>(), int(ff_sum["odd_cones"].size()));
  EXPECT_GT(ff_sum["fixed_faces"].get<int>(), 0);  // faces next to the cube edges
  EXPECT_TRUE(std::isfinite(ff_sum["energy"].get<double>()));

  // The output is the refined mesh, in the input's units: original vertices first, unmoved.
  core::Mesh in = core::read_mesh(input);
  core::Mesh out = core::read_mesh(dir / "out.obj");
  EXPECT_EQ(out.num_vertices(), fs_sum["vertices"].get<int>());
  EXPECT_EQ(out.num_faces(), fs_sum["faces"].get<int>());
  ASSERT_GT(out.num_vertices(), in.num_vertices());
  EXPECT_LT((out.vertices.topRows(in.num_vertices()) - in.vertices).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(out.vertices.col(0).maxCoeff(), 3.4);  // user units (cube [-1.5, 3.5] in x), not area 1

  // The artifacts in the cache read back through the codecs and match the summaries.
  const auto fm_loaded = registry.codec("FeatureMesh").load(r.stages[1].cache_dir);
  const auto& fm = pipeline::artifact_value<pipeline::FeatureMeshArtifact>(fm_loaded, "features");
  EXPECT_EQ(int(fm.features.feature_corners.size()), fs_sum["corners"].get<int>());
  const auto ff_loaded = registry.codec("FrameField").load(r.stages[2].cache_dir);
  const auto& field = pipeline::artifact_value<pipeline::FrameFieldArtifact>(ff_loaded, "frame_field").field;
  EXPECT_EQ(int(field.face_angle.size()), fm.features.mesh.num_faces());
  EXPECT_EQ(int(field.cones.size()), ff_sum["num_cones"].get<int>());
}

TEST_F(StagesPipelineTest, OnlyChangedStagesAndTheirSuccessorsRerun) {
  RunResult a = run(config());
  RunResult same = run(config());
  EXPECT_EQ(cached(same), (std::vector<bool>{true, true, true}));

  // A frame_field option: load and features served from the cache.
  RunResult b = run(config({"stages.frame_field.smoothing_steps=2"}));
  EXPECT_EQ(cached(b), (std::vector<bool>{true, true, false}));
  EXPECT_EQ(b.stages[1].key, a.stages[1].key);
  EXPECT_NE(b.stages[2].key, a.stages[2].key);

  // A features option: features and frame_field re-run, load does not.
  RunResult c = run(config({"stages.features.sharp_angle_deg=45", "stages.frame_field.smoothing_steps=2"}));
  EXPECT_EQ(cached(c), (std::vector<bool>{true, false, false}));
  EXPECT_EQ(c.stages[0].key, a.stages[0].key);
  EXPECT_NE(c.stages[2].key, b.stages[2].key);  // the input key changed

  // --until features: two stages, no output.
  fs::remove(dir / "out.obj");
  RunOptions until;
  until.until = "features";
  RunResult u = run(config({"stages.features.sharp_angle_deg=50"}), until);
  ASSERT_EQ(u.stages.size(), 2u);
  EXPECT_EQ(cached(u), (std::vector<bool>{true, false}));
  EXPECT_FALSE(u.output_written);
  EXPECT_FALSE(fs::exists(dir / "out.obj"));
  // ... and the full run afterwards reuses that features entry.
  RunResult after = run(config({"stages.features.sharp_angle_deg=50"}));
  EXPECT_EQ(cached(after), (std::vector<bool>{true, true, false}));
  EXPECT_TRUE(fs::exists(dir / "out.obj"));
}

TEST_F(StagesPipelineTest, DebugObjsAreStoredInTheCacheEntry) {
  RunResult r = run(config({"stages.features.write_debug_obj=true", "stages.frame_field.write_debug_obj=true"}));
  const Json& fs_sum = r.stages[1].summary;
  ASSERT_EQ(fs_sum["debug_obj"], "features.obj");
  std::string fobj = tu::slurp(r.stages[1].cache_dir + "/features.obj");
  EXPECT_EQ(count_prefix(fobj, "l "), fs_sum["constrained_edges"].get<int>());
  EXPECT_EQ(count_prefix(fobj, "p "), fs_sum["corners"].get<int>());
  EXPECT_EQ(count_prefix(fobj, "f "), fs_sum["faces"].get<int>());
  EXPECT_EQ(count_prefix(fobj, "g curve_"), fs_sum["curves"].get<int>());
  const Json& ff_sum = r.stages[2].summary;
  ASSERT_EQ(ff_sum["debug_obj"], "frame_field.obj");
  std::string xobj = tu::slurp(r.stages[2].cache_dir + "/frame_field.obj");
  EXPECT_EQ(count_prefix(xobj, "l "), 2 * fs_sum["faces"].get<int>());  // two segments per face
  EXPECT_EQ(count_prefix(xobj, "p "), ff_sum["num_cones"].get<int>());
  // The debug files are listed (with their SHA-256) in the manifest, so a damaged one is detected.
  Json m = Json::parse(tu::slurp(r.stages[2].cache_dir + "/manifest.json"));
  EXPECT_EQ(m["files"]["frame_field.obj"]["sha256"].get<std::string>().size(), 64u);
  // Served from the cache, the summary still names the file.
  RunResult again = run(config({"stages.features.write_debug_obj=true", "stages.frame_field.write_debug_obj=true"}));
  EXPECT_TRUE(again.stages[2].cached);
  EXPECT_EQ(again.stages[2].summary["debug_obj"], "frame_field.obj");
}

TEST_F(StagesPipelineTest, DeterministicArtifactsAndCorruptEntriesRecomputed) {
  RunResult a = run(config({}, "a.obj", "c1"));
  RunResult b = run(config({}, "b.obj", "c2"));
  EXPECT_EQ(cached(b), (std::vector<bool>{false, false, false}));
  EXPECT_EQ(tu::slurp(a.stages[1].cache_dir + "/feature_mesh.bin"), tu::slurp(b.stages[1].cache_dir + "/feature_mesh.bin"));
  EXPECT_EQ(tu::slurp(a.stages[2].cache_dir + "/frame_field.bin"), tu::slurp(b.stages[2].cache_dir + "/frame_field.bin"));
  EXPECT_EQ(tu::slurp(dir / "a.obj"), tu::slurp(dir / "b.obj"));

  // Truncate the cached feature mesh: detected, features recomputed, same bytes again.
  const std::string bin = a.stages[1].cache_dir + "/feature_mesh.bin";
  const std::string good = tu::slurp(bin);
  tu::spit(bin, good.substr(0, good.size() / 2));
  RunResult c = run(config({}, "a.obj", "c1"));
  EXPECT_EQ(cached(c), (std::vector<bool>{true, false, true}));
  EXPECT_NE(c.stages[1].note.find("corrupt cache entry"), std::string::npos) << c.stages[1].note;
  EXPECT_EQ(tu::slurp(bin), good);
  EXPECT_EQ(tu::slurp(dir / "a.obj"), tu::slurp(dir / "b.obj"));
}

TEST_F(StagesPipelineTest, FeatureEdgeFileIsAnInputAndStageErrorsNameTheStage) {
  core::Mesh cube = core::read_mesh(input);
  // A free edge of the cube (inside a face) as a user feature.
  const int a = cube.triangles(4, 0), b = cube.triangles(4, 1);
  tu::spit(dir / "edges.txt", std::to_string(a) + " " + std::to_string(b) + "\n");
  RunResult r = run(config({"stages.features.feature_edges_file=" + (dir / "edges.txt")}));
  EXPECT_EQ(r.stages[1].summary["user_edges"], 1);
  RunResult same = run(config({"stages.features.feature_edges_file=" + (dir / "edges.txt")}));
  EXPECT_EQ(cached(same), (std::vector<bool>{true, true, true}));
  tu::spit(dir / "edges.txt", std::to_string(a) + " " + std::to_string(b) + "\n# changed\n");
  RunResult changed = run(config({"stages.features.feature_edges_file=" + (dir / "edges.txt")}));
  EXPECT_EQ(cached(changed), (std::vector<bool>{true, false, false}));  // content is part of the key

  auto stage_error = [&](const std::vector<std::string>& sets) -> pipeline::StageError {
    try {
      run(config(sets));
    } catch (const pipeline::StageError& e) {
      return e;
    }
    ADD_FAILURE() << "no stage error";
    return pipeline::StageError("", core::ErrorCode::internal, "");
  };
  pipeline::StageError missing = stage_error({"stages.features.feature_edges_file=" + (dir / "none.txt")});
  EXPECT_EQ(missing.stage(), "features");
  EXPECT_EQ(missing.code(), core::ErrorCode::missing_input);
  pipeline::StageError not_edge = stage_error({"stages.features.user_feature_edges=[[0,1000000]]"});
  EXPECT_EQ(not_edge.stage(), "features");
  EXPECT_EQ(not_edge.code(), core::ErrorCode::bad_input_data);
  pipeline::StageError seed = stage_error({"stages.frame_field.seed_face=100000"});
  EXPECT_EQ(seed.stage(), "frame_field");
  EXPECT_EQ(seed.code(), core::ErrorCode::bad_input_data);
  EXPECT_NE(std::string(seed.what()).find("seed_face 100000 out of range"), std::string::npos) << seed.what();
}

}  // namespace
