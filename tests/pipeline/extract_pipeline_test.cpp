// Stage `extract` inside the whole pipeline: the invariants of 8.1 on the bundled example (spot)
// and on its map with collapsed and folded triangles,
// smoothing on/off reported side by side, OBJ and PLY outputs, and the partial mesh + report written
// beside the output when the stage fails and write_partial is on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/log.h"
#include "core/mesh_io.h"
#include "core/mesh_generators.h"
#include "extract/quad_mesh.h"
#include "extract/quad_metrics.h"
#include "pipeline/config.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/product.h"
#include "pipeline/quantize_artifact.h"
#include "pipeline/runner.h"
#include "pipeline_test_util.h"
#include "tests/support/shared_data.h"
#include "tests/support/igm_generators.h"
#include "extract/exact_predicates.h"
#include "extract/extract_quads.h"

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
// Sum of the signed uv areas of the map's triangles (= #quads of a valid IGM), computed here
// independently of the extractor.
double uv_area(const rsp::quantize::IntegerGridMap& igm) {
  double area = 0.0;
  for (int f = 0; f < igm.mesh.num_faces(); ++f) {
    const Eigen::Vector2d a = igm.corner_uv[3 * f], b = igm.corner_uv[3 * f + 1], d = igm.corner_uv[3 * f + 2];
    area += 0.5 * ((b - a).x() * (d - a).y() - (b - a).y() * (d - a).x());
  }
  return area;
}

double volume(const core::MatX3d& X, const std::vector<std::vector<int>>& faces) {
  double v = 0.0;
  for (const auto& f : faces)
    for (size_t i = 1; i + 1 < f.size(); ++i)
      v += X.row(f[0]).dot(X.row(f[i]).cross(X.row(f[i + 1]))) / 6.0;
  return v;
}

// Perturbs spot's real integer-grid map: up to `count` interior, regular, non-feature vertices with
// disjoint stars are moved to the midpoint of the edge opposite to them in their first triangle,
// then `push` times further along (0: that triangle collapses to a segment; > 0: it folds over).
// Only moves that keep the other triangles of the star positive are made. Returns the moves made.
int perturb_igm(rsp::quantize::IntegerGridMap& igm, int count, double push) {
  const core::HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  std::vector<char> blocked(igm.mesh.num_vertices(), 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.is_boundary_edge(e) || igm.edge_feature[e]) {
      blocked[topo.from(topo.edge_h0(e))] = 1;
      blocked[topo.to(topo.edge_h0(e))] = 1;
    }
  int made = 0;
  for (int v = 0; v < igm.mesh.num_vertices() && made < count; v += 7) {
    if (blocked[v] || igm.vertex_index_quarters[v] != 0 || topo.is_boundary_vertex(v)) continue;
    const std::vector<int> ring = topo.vertex_corners(v);
    bool free = true;
    for (int h : ring) free = free && !blocked[topo.to(h)];
    if (!free) continue;
    const int h = ring[0];
    const Eigen::Vector2d p = igm.corner_uv[h], n1 = igm.corner_uv[core::HalfedgeMesh::next(h)],
                          n2 = igm.corner_uv[core::HalfedgeMesh::prev(h)];
    const Eigen::Vector2d m = 0.5 * (n1 + n2);
    const Eigen::Vector2d delta = (m - p) * (1.0 + push);
    auto moved = igm;
    rsp::testing::move_vertex_uv(moved, v, delta.x(), delta.y());
    if (push == 0.0 && rsp::extract::orient2d(moved.corner_uv[h], n1, n2) != 0) continue;
    bool ok = true;
    for (size_t i = 1; i < ring.size(); ++i) {
      const int c = ring[i];
      ok = ok && rsp::extract::orient2d(moved.corner_uv[c], moved.corner_uv[core::HalfedgeMesh::next(c)],
                                        moved.corner_uv[core::HalfedgeMesh::prev(c)]) > 0;
    }
    if (!ok) continue;
    igm = std::move(moved);
    ++made;
    blocked[v] = 1;
    for (int c : ring) {
      blocked[topo.to(c)] = 1;
      for (int c2 : topo.vertex_corners(topo.to(c))) blocked[topo.to(c2)] = 1;
    }
  }
  return made;
}

// Real-data robustness of the two fallbacks: spot's map with collapsed triangles and with folds
// (which cover grid points or not) still gives a valid pure quad mesh with #quads = uv area, the
// same Euler characteristic and the cone valences.
// (Called from the spot test below, which has the map already.)
void expect_perturbed_maps_extract(const rsp::quantize::IntegerGridMap& igm0) {
  const auto reference = rsp::extract::extract_quad_mesh(igm0);
  for (double push : {0.0, 0.6}) {
    auto igm = igm0;
    const int made = perturb_igm(igm, 25, push);
    EXPECT_GE(made, 15) << "push " << push;
    const auto x = rsp::extract::extract_quad_mesh(igm);
    std::fprintf(stderr, "perturbed spot map: push %.1f, %d vertices moved, %d degenerate, %d fold regions repaired\n",
                 push, made, x.report.num_faces_degenerate, x.report.num_fold_regions_repaired);
    if (push == 0.0) {
      // Each move collapses its triangle exactly in the raw map; sanitization may re-truncate a few.
      EXPECT_GE(x.report.num_faces_degenerate, made - 3);
      EXPECT_LE(x.report.num_faces_degenerate, made);
      EXPECT_EQ(x.report.num_fold_regions_repaired, 0);
    } else {
      EXPECT_EQ(x.report.num_faces_degenerate, 0);
      EXPECT_GE(x.report.num_fold_regions_repaired, 1) << "some of the folds cover grid points";
    }
    EXPECT_EQ(x.mesh.num_quads(), reference.mesh.num_quads()) << "push " << push;
    const rsp::extract::QuadMeshCheck c = rsp::extract::check_quad_mesh(x.mesh);
    EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
    EXPECT_EQ(c.euler_characteristic, 2);
    EXPECT_EQ(c.num_boundary_loops, 0);
    int cones = 0;
    for (int v = 0; v < x.mesh.num_vertices(); ++v) {
      const int src = x.mesh.vertex_source[v];
      const int qi = src >= 0 ? igm.vertex_index_quarters[src] : 0;
      cones += qi != 0;
      EXPECT_EQ(c.valence[v], 4 - qi);
    }
    EXPECT_EQ(cones, reference.report.num_cones);
  }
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
  expect_perturbed_maps_extract(igm);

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
  EXPECT_NEAR(uv_area(igm), q.num_quads(), 1e-6);
  // Valence at each cone from its index; every other interior vertex has valence 4.
  int cones = 0, cones_seen = 0;
  for (int v = 0; v < igm.mesh.num_vertices(); ++v) cones += !topo.is_boundary_vertex(v) && igm.vertex_index_quarters[v] != 0;
  for (int v = 0; v < q.num_vertices(); ++v) {
    const int src = q.vertex_source[v];
    const int qi = src >= 0 ? igm.vertex_index_quarters[src] : 0;
    if (qi != 0) ++cones_seen;
    if (!c.on_boundary[v]) {
      EXPECT_EQ(c.valence[v], 4 - qi) << "quad vertex " << v << " on mesh vertex " << src;
    }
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
  EXPECT_FALSE(m.contains("remeshed_surface"));  // spot is not remeshed: one set of distances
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
  // Hausdorff is dominated by the chords of the coarse quads (0.0107 unsmoothed, 0.0118 smoothed at
  // this session's upstream state); smoothing keeps vertices on the surface and may not add more
  // than a quarter to it.
  EXPECT_LT(ms["hausdorff"].get<double>(), 1.25 * m["hausdorff"].get<double>());
  EXPECT_LT(ms["hausdorff"].get<double>(), 0.02);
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

// A remeshed input (features.remesh = auto: an open cylinder of full-height slivers, 0.9 deg corners):
// the distances are measured against the user's original triangles, the values against the remeshed
// surface the map lives on are kept beside them. The quad vertices lie on the remeshed surface
// (distance 0 there) but off the original 400-gon prism by the chords of the remeshed triangles.
TEST_F(ExtractPipelineTest, RemeshedInputIsMeasuredAgainstTheOriginalTriangles) {
  const core::Mesh cylinder = core::make_open_cylinder(400, 2);
  core::write_obj(dir / "sliver_cylinder.obj", cylinder);
  const pipeline::RunResult r = pipeline::run_pipeline(
      config(dir / "sliver_cylinder.obj", "cylinder.obj", {{"faces", 300}}, {"stages.features.remesh_faces=2000"}),
      registry, {});
  ASSERT_TRUE(r.output_written);
  EXPECT_TRUE(record(r, "features").summary.value("remeshed", false));
  const auto xa = registry.codec(pipeline::kExtractArtifactType).load(record(r, "extract").cache_dir);
  const auto& ex = pipeline::artifact_value<pipeline::ExtractArtifact>(xa, "extract");
  const Json m = Json::parse(tu::slurp(dir / "cylinder.metrics.json"));
  EXPECT_EQ(m, ex.metrics);
  ASSERT_TRUE(m.contains("remeshed_surface"));
  EXPECT_EQ(m["distances_against"], "original input (remeshed by features.remesh)");
  // The same numbers as the metrics of the output against the original file, computed here.
  const core::Mesh original = core::read_mesh(dir / "sliver_cylinder.obj");
  const rsp::extract::QuadMetrics o = rsp::extract::compute_quad_metrics(ex.mesh, original);
  // (Up to round-off: the stage's input went through the load normalization and back.)
  EXPECT_NEAR(m["hausdorff"].get<double>(), o.hausdorff, 1e-9 * o.hausdorff);
  EXPECT_NEAR(m["mean_distance"].get<double>(), o.mean_distance, 1e-9 * o.mean_distance);
  EXPECT_NEAR(m["vertex_distance_max"].get<double>(), o.vertex_distance_max, 1e-9 * o.vertex_distance_max);
  // On the remeshed surface the quad vertices are exact; against the prism they are off by a chord
  // sagitta: with edges of about 0.12 on radius 1, about 0.12^2 / 8 = 0.002, i.e. below 0.1% of the diagonal.
  const Json& rs = m["remeshed_surface"];
  EXPECT_LT(rs["vertex_distance_max"].get<double>(), 1e-9);
  EXPECT_GT(m["vertex_distance_max"].get<double>(), 1e-6);
  EXPECT_LT(m["vertex_distance_max"].get<double>(), 1e-3);
  EXPECT_EQ(m["euler_input"], 0);
  EXPECT_EQ(m["euler_output"], 0);
  EXPECT_EQ(m["boundary_loops_input"], 2);
  EXPECT_EQ(rs["boundary_loops_input"], 2);
  // The remeshed surface is inscribed in the input (chords): the same box up to a sagitta.
  EXPECT_NEAR(m["bbox_diagonal"].get<double>(), rs["bbox_diagonal"].get<double>(), 1e-3);
  EXPECT_LE(rs["bbox_diagonal"].get<double>(), m["bbox_diagonal"].get<double>() + 1e-12);
}

// alligator (shared data, one boundary loop): the output boundary loop has more than 256 grid edges
// (the face walk used to give up there, and the stage failed with 16 rejected faces).
TEST_F(ExtractPipelineTest, AlligatorLongBoundaryLoopSatisfiesTheInvariants) {
  RSP_REQUIRE_SHARED_MESH("alligator.obj");
  const pipeline::RunResult r =
      pipeline::run_pipeline(config(tu::shared_mesh_path("alligator.obj"), "alligator.obj", {{"faces", 4000}}), registry, {});
  ASSERT_TRUE(r.output_written);
  const auto qa = registry.codec(pipeline::kQuantizeArtifactType).load(record(r, "quantize").cache_dir);
  const auto& igm = pipeline::artifact_value<pipeline::QuantizeArtifact>(qa, "quantize").igm;
  const auto xa = registry.codec(pipeline::kExtractArtifactType).load(record(r, "extract").cache_dir);
  const auto& ex = pipeline::artifact_value<pipeline::ExtractArtifact>(xa, "extract");
  const rsp::extract::QuadMesh& q = ex.mesh;
  const rsp::extract::QuadMeshCheck c = rsp::extract::check_quad_mesh(q);
  EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
  EXPECT_EQ(c.num_isolated_vertices, 0);
  const core::HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  EXPECT_EQ(c.euler_characteristic, topo.euler_characteristic());
  EXPECT_EQ(c.euler_characteristic, 1);
  EXPECT_EQ(c.num_boundary_loops, 1);
  int boundary_vertices = 0;
  for (int v = 0; v < q.num_vertices(); ++v) boundary_vertices += c.on_boundary[v] != 0;
  EXPECT_GT(boundary_vertices, 256);  // one loop: as many edges as vertices
  EXPECT_NEAR(uv_area(igm), q.num_quads(), 1e-6);
  int cones = 0, cones_seen = 0;
  for (int v = 0; v < igm.mesh.num_vertices(); ++v) cones += !topo.is_boundary_vertex(v) && igm.vertex_index_quarters[v] != 0;
  for (int v = 0; v < q.num_vertices(); ++v) {
    const int src = q.vertex_source[v];
    const int qi = src >= 0 ? igm.vertex_index_quarters[src] : 0;
    if (!c.on_boundary[v]) {
      cones_seen += qi != 0;
      EXPECT_EQ(c.valence[v], 4 - qi) << "quad vertex " << v << " on mesh vertex " << src;
    }
  }
  EXPECT_EQ(cones_seen, cones);
  EXPECT_GT(cones, 0);
  EXPECT_EQ(ex.metrics["interior_irregular"], cones);
  EXPECT_LT(ex.metrics["vertex_distance_max"].get<double>(), 1e-9);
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
