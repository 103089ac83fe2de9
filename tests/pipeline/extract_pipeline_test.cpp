// Stage `extract` inside the whole pipeline: the invariants of 8.1 on the bundled example (spot),
// smoothing on/off reported side by side, OBJ and PLY outputs, and the partial mesh + report written
// beside the output when the stage fails and write_partial is on.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/log.h"
#include "core/mesh_io.h"
#include "core/mesh_generators.h"
#include "extract/quad_mesh.h"
#include "pipeline/config.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/product.h"
#include "pipeline/quantize_artifact.h"
#include "pipeline/runner.h"
#include "pipeline_test_util.h"

namespace {
namespace core = rsp::core;
namespace pipeline = rsp::pipeline;
namespace tu = rsp::testing;
namespace fs = std::filesystem;
using pipeline::Json;

class ExtractPipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry = pipeline::product_registry();
    core::set_log_level(core::LogLevel::quiet);
  }
  void TearDown() override { core::set_log_level(core::LogLevel::info); }

  pipeline::Config config(const std::string& input, const std::string& output, const Json& target,
                          const std::vector<std::string>& sets = {}) {
    pipeline::ConfigOverrides o;
    o.set = sets;
    Json raw = {{"version", 1}, {"input", input}, {"output", output}, {"target", target}, {"cache", {{"dir", "cache"}}}};
    return pipeline::resolve_config(raw, dir.path(), "test", registry, o);
  }
  const pipeline::StageRecord& record(const pipeline::RunResult& r, const std::string& stage) {
    for (const auto& s : r.stages)
      if (s.stage == stage) return s;
    throw std::runtime_error("no stage " + stage);
  }
  pipeline::StageRegistry registry;
  tu::ScratchDir dir;
};

// Signed volume of a closed polygon mesh (fan-triangulated faces).
double volume(const core::MatX3d& X, const std::vector<std::vector<int>>& faces) {
  double v = 0.0;
  for (const auto& f : faces)
    for (size_t i = 1; i + 1 < f.size(); ++i)
      v += X.row(f[0]).dot(X.row(f[i]).cross(X.row(f[i + 1]))) / 6.0;
  return v;
}

TEST_F(ExtractPipelineTest, SpotOutputSatisfiesEveryInvariantWithAndWithoutSmoothing) {
  const pipeline::RunResult r = pipeline::run_pipeline(config(tu::spot_path(), "spot.obj", {{"faces", 1500}}), registry, {});
  ASSERT_TRUE(r.output_written);
  const auto& qrec = record(r, "quantize");
  const auto& xrec = record(r, "extract");
  const auto qa = registry.codec(pipeline::kQuantizeArtifactType).load(qrec.cache_dir);
  const auto& igm = pipeline::artifact_value<pipeline::QuantizeArtifact>(qa, "quantize").igm;
  const auto xa = registry.codec(pipeline::kExtractArtifactType).load(xrec.cache_dir);
  const auto& ex = pipeline::artifact_value<pipeline::ExtractArtifact>(xa, "extract");
  const rsp::extract::QuadMesh& q = ex.mesh;
  ASSERT_GT(q.num_quads(), 500);

  // Pure quads with 4 distinct vertices, edge- and vertex-manifold, consistently oriented, no isolated vertices.
  const rsp::extract::QuadMeshCheck c = rsp::extract::check_quad_mesh(q);
  EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
  EXPECT_EQ(c.num_isolated_vertices, 0);
  // chi and holes as the input (spot: a closed sphere).
  const core::HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  EXPECT_EQ(c.euler_characteristic, topo.euler_characteristic());
  EXPECT_EQ(c.euler_characteristic, 2);
  EXPECT_EQ(c.num_boundary_loops, topo.num_boundary_loops());
  // #quads = sum of the uv areas of the integer-grid map.
  double uv_area = 0.0;
  for (int f = 0; f < igm.mesh.num_faces(); ++f) {
    const Eigen::Vector2d a = igm.corner_uv[3 * f], b = igm.corner_uv[3 * f + 1], d = igm.corner_uv[3 * f + 2];
    uv_area += 0.5 * ((b - a).x() * (d - a).y() - (b - a).y() * (d - a).x());
  }
  EXPECT_NEAR(uv_area, q.num_quads(), 1e-6);
  // Valence at each cone from its index; every other interior vertex has valence 4.
  int cones = 0, cones_seen = 0;
  for (int v = 0; v < igm.mesh.num_vertices(); ++v) cones += !topo.is_boundary_vertex(v) && igm.vertex_index_quarters[v] != 0;
  for (int v = 0; v < q.num_vertices(); ++v) {
    const int src = q.vertex_source[v];
    const int qi = src >= 0 ? igm.vertex_index_quarters[src] : 0;
    if (qi != 0) ++cones_seen;
    if (!c.on_boundary[v]) EXPECT_EQ(c.valence[v], 4 - qi) << "quad vertex " << v << " on mesh vertex " << src;
  }
  EXPECT_EQ(cones_seen, cones);
  EXPECT_GT(cones, 0);
  // Orientation: the same outward orientation and about the same volume as the input.
  std::vector<std::vector<int>> faces, tris;
  for (const auto& f : q.quads) faces.emplace_back(f.begin(), f.end());
  for (int f = 0; f < igm.mesh.num_faces(); ++f)
    tris.push_back({igm.mesh.triangles(f, 0), igm.mesh.triangles(f, 1), igm.mesh.triangles(f, 2)});
  const core::Mesh user_input = core::read_mesh(tu::spot_path());
  std::vector<std::vector<int>> user_tris;
  for (int f = 0; f < user_input.num_faces(); ++f)
    user_tris.push_back({user_input.triangles(f, 0), user_input.triangles(f, 1), user_input.triangles(f, 2)});
  const double vin = volume(user_input.vertices, user_tris), vout = volume(q.vertices, faces);
  EXPECT_GT(vin, 0.0);
  EXPECT_NEAR(vout / vin, 1.0, 0.03);
  // metrics.json beside the output, vertices on the surface, the irregular vertices are the cones.
  const Json m = Json::parse(tu::slurp(dir / "spot.metrics.json"));
  EXPECT_EQ(m, ex.metrics);
  EXPECT_EQ(m["num_faces"], q.num_quads());
  EXPECT_EQ(m["interior_irregular"], cones);
  EXPECT_EQ(m["boundary_irregular"], 0);
  EXPECT_LT(m["vertex_distance_max"].get<double>(), 1e-9);
  EXPECT_EQ(m["smoothing"]["iterations"], 0);
  EXPECT_FALSE(m.contains("unsmoothed"));
  EXPECT_EQ(m["euler_input"], 2);
  EXPECT_EQ(m["euler_output"], 2);
  int hist = 0;
  for (const auto& h : m["angle_deviation_deg"]["histogram"]) hist += h.get<int>();
  EXPECT_EQ(hist, q.num_quads());

  // Smoothing on: only extract reruns; the unsmoothed metrics are kept beside the smoothed ones.
  const pipeline::RunResult s = pipeline::run_pipeline(
      config(tu::spot_path(), "spot_smooth.obj", {{"faces", 1500}}, {"stages.extract.smooth_iterations=10"}),
      registry, {});
  for (const auto& rec : s.stages) EXPECT_EQ(rec.cached, rec.stage != "extract") << rec.stage;
  const Json ms = Json::parse(tu::slurp(dir / "spot_smooth.metrics.json"));
  Json unsmoothed = m;
  unsmoothed.erase("smoothing");
  EXPECT_EQ(ms["unsmoothed"], unsmoothed);
  EXPECT_EQ(ms["smoothing"]["iterations"], 10);
  EXPECT_EQ(ms["num_faces"], m["num_faces"]);
  EXPECT_LT(ms["angle_deviation_deg"]["mean"].get<double>(), m["angle_deviation_deg"]["mean"].get<double>());
  EXPECT_LT(ms["angle_deviation_deg"]["median"].get<double>(), m["angle_deviation_deg"]["median"].get<double>());
  EXPECT_LT(ms["hausdorff"].get<double>(), 0.01);
  EXPECT_LT(ms["vertex_distance_max"].get<double>(), 1e-9);
  EXPECT_GE(ms["smoothing"]["fixed_vertices"].get<int>(), cones);
  EXPECT_EQ(ms["interior_irregular"], cones);

  // PLY output of the same artifact (everything cached).
  const pipeline::RunResult p = pipeline::run_pipeline(config(tu::spot_path(), "spot.ply", {{"faces", 1500}}), registry, {});
  EXPECT_TRUE(p.output_written);
  for (const auto& rec : p.stages) EXPECT_TRUE(rec.cached) << rec.stage;
  core::ReadReport rr;
  const core::Mesh ply = core::read_mesh(dir / "spot.ply", &rr);
  EXPECT_EQ(rr.faces_read, q.num_quads());
  EXPECT_EQ(rr.polygons_triangulated, q.num_quads());
  ASSERT_EQ(ply.num_vertices(), q.num_vertices());
  EXPECT_EQ((ply.vertices - q.vertices).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(Json::parse(tu::slurp(dir / "spot.metrics.json")), m);
}

TEST_F(ExtractPipelineTest, WritePartialPutsThePartialMeshAndReportBesideTheOutput) {
  const std::string cube = dir / "cube.obj";
  core::Mesh m = core::make_cube(3);
  m.vertices *= 2.5;
  core::write_obj(cube, m);
  // One triangle per trace: grid edges that cross a mesh edge cannot be traced.
  const auto c = config(cube, "res/out.obj", {{"edge_length", 1.0}},
                        {"stages.extract.max_trace_steps=1", "stages.extract.write_partial=true"});
  fs::create_directories(dir / "res");
  try {
    pipeline::run_pipeline(c, registry, {});
    FAIL() << "extract should fail";
  } catch (const pipeline::StageError& e) {
    EXPECT_EQ(e.stage(), "extract");
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("more than max_trace_steps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("res/out_report.txt"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "res/out.obj"));
  ASSERT_TRUE(fs::exists(dir / "res/out_partial.obj"));
  const std::string report = tu::slurp(dir / "res/out_report.txt");
  EXPECT_EQ(report.rfind("status: failed\nstage: extract\n", 0), 0u) << report;
  EXPECT_NE(report.find("error: trace from grid vertex"), std::string::npos) << report;
  EXPECT_NE(report.find("holes"), std::string::npos) << report;
  // Without write_partial nothing is written.
  const auto d = config(cube, "res2/out.obj", {{"edge_length", 1.0}}, {"stages.extract.max_trace_steps=1"});
  EXPECT_THROW(pipeline::run_pipeline(d, registry, {}), pipeline::StageError);
  EXPECT_FALSE(fs::exists(dir / "res2/out_partial.obj"));
}

}  // namespace
