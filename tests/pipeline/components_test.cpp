// Several connected components (pipeline/components.h): the split with its per-component targets and
// transforms, and the product pipeline run once per component with a merged output and metrics.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "pipeline/components.h"
#include "pipeline/config.h"
#include "pipeline/product.h"
#include "pipeline/runner.h"
#include "tests/pipeline/pipeline_test_util.h"

using namespace rsp;

namespace {

core::Mesh concat(const std::vector<core::Mesh>& parts) {
  core::Mesh m;
  int V = 0, F = 0;
  for (const auto& p : parts) { V += p.num_vertices(); F += p.num_faces(); }
  m.vertices.resize(V, 3);
  m.triangles.resize(F, 3);
  int v = 0, f = 0;
  for (const auto& p : parts) {
    m.vertices.middleRows(v, p.num_vertices()) = p.vertices;
    m.triangles.middleRows(f, p.num_faces()) = (p.triangles.array() + v).matrix();
    v += p.num_vertices();
    f += p.num_faces();
  }
  return m;
}

core::Mesh translated(core::Mesh m, double scale, double dx) {
  m.vertices *= scale;
  m.vertices.col(0).array() += dx;
  return m;
}

// A tetrahedron with edge ~0.1 (area ~0.017): far below one quad of edge 0.5.
core::Mesh tiny_tetrahedron(double dx) {
  core::Mesh t;
  t.vertices.resize(4, 3);
  t.vertices << 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1;
  t.vertices.col(0).array() += dx;
  t.triangles.resize(4, 3);
  t.triangles << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return t;
}

// Cube of side 2 (area 24), cube of side 1 (area 6), a tiny tetrahedron: target 120 quads of edge 0.5.
core::Mesh part_with_fasteners() {
  return concat({core::make_cube(4), translated(core::make_cube(2), 0.5, 4.0), tiny_tetrahedron(7.0)});
}

struct Census {
  int quads = 0, triangles = 0, vertices = 0;
};
Census census(const std::string& path) {
  Census c;
  std::istringstream in(rsp::testing::slurp(path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag, tok;
    ls >> tag;
    if (tag == "v") ++c.vertices;
    if (tag != "f") continue;
    int n = 0;
    while (ls >> tok) ++n;
    c.quads += n == 4;
    c.triangles += n == 3;
  }
  return c;
}

}  // namespace

TEST(Components, SplitGivesAreaSharesTargetsAndExactTransforms) {
  pipeline::MeshArtifact whole;
  whole.mesh = part_with_fasteners();
  const core::Mesh user = whole.mesh;
  whole.transform = core::normalize_area(whole.mesh);
  pipeline::TargetSpec target;
  target.faces = 120;
  const auto pieces = pipeline::split_components(whole, target);
  ASSERT_EQ(pieces.size(), 3u);
  const double tet_area = 3 * 0.005 + std::sqrt(3.0) / 4 * 0.02;
  const double total = 30 + tet_area;
  EXPECT_EQ(pieces[0].artifact.mesh.num_faces(), 192);
  EXPECT_EQ(pieces[1].artifact.mesh.num_faces(), 48);
  EXPECT_EQ(pieces[2].artifact.mesh.num_faces(), 4);
  EXPECT_NEAR(pieces[0].area_user, 24, 1e-9);
  EXPECT_NEAR(pieces[1].area_user, 6, 1e-9);
  EXPECT_NEAR(pieces[0].area_share, 24 / total, 1e-12);
  EXPECT_EQ(pieces[0].target.faces, 96);  // 120 * 24 / 30.0...: round(95.93)
  EXPECT_EQ(pieces[1].target.faces, 24);
  EXPECT_NEAR(pieces[2].expected_quads, 120 * tet_area / total, 1e-9);
  EXPECT_FALSE(pieces[0].too_small);
  EXPECT_FALSE(pieces[1].too_small);
  EXPECT_TRUE(pieces[2].too_small);
  // Each piece is normalized on its own and maps back to the user's coordinates.
  for (const auto& p : pieces) {
    EXPECT_NEAR(core::surface_area(p.artifact.mesh), 1.0, 1e-12) << p.index;
    double err = 0;
    for (int v = 0; v < p.artifact.mesh.num_vertices(); ++v)
      err = std::max(err, (p.artifact.transform.to_user(p.artifact.mesh.vertices.row(v).transpose()) -
                           user.vertices.row(p.vertex_ids[v]).transpose()).norm());
    EXPECT_LT(err, 1e-12) << p.index;
  }
  // Edge-length targets are not split.
  pipeline::TargetSpec edge;
  edge.kind = pipeline::TargetSpec::Kind::edge_length;
  edge.edge_length = 0.5;
  const auto by_length = pipeline::split_components(whole, edge);
  EXPECT_EQ(by_length[1].target.kind, pipeline::TargetSpec::Kind::edge_length);
  EXPECT_DOUBLE_EQ(by_length[1].target.edge_length, 0.5);
  EXPECT_NEAR(by_length[1].expected_quads, 24.0, 1e-9);
  EXPECT_NE(pipeline::component_seed_key("k", 0), pipeline::component_seed_key("k", 1));
}

TEST(Components, EveryPartIsRemeshedAndTheSmallOneIsKeptOrDropped) {
  rsp::testing::ScratchDir dir;
  core::write_obj(dir / "assembly.obj", part_with_fasteners());
  const pipeline::StageRegistry registry = pipeline::product_registry();
  pipeline::ConfigOverrides o;
  o.input = dir / "assembly.obj";
  o.output = dir / "out/assembly_quads.obj";
  o.cache_dir = dir / "cache";
  o.set = {"target.faces=120"};
  const pipeline::Config cfg = pipeline::builtin_default_config(registry, o);
  const pipeline::RunResult r = pipeline::run_pipeline(cfg, registry, {});
  ASSERT_TRUE(r.output_written);
  ASSERT_EQ(r.components.size(), 3u);
  EXPECT_EQ(r.components[0].status, "remeshed");
  EXPECT_EQ(r.components[1].status, "remeshed");
  EXPECT_EQ(r.components[2].status, "kept");
  EXPECT_EQ(r.components[0].stages.size(), 7u);  // features .. extract
  const Census c = census(dir / "out/assembly_quads.obj");
  EXPECT_EQ(c.quads, 96 + 24);  // 4 x 4 and 2 x 2 quads per cube face
  EXPECT_EQ(c.triangles, 4);    // the tetrahedron as it was
  const pipeline::Json m = pipeline::Json::parse(rsp::testing::slurp(dir / "out/assembly_quads.metrics.json"));
  ASSERT_EQ(m["components"].size(), 3u);
  EXPECT_EQ(m["components"][0]["metrics"]["num_faces"], 96);
  EXPECT_EQ(m["components"][1]["metrics"]["num_faces"], 24);
  EXPECT_EQ(m["components"][1]["metrics"]["euler_output"], 2);
  EXPECT_EQ(m["components"][2]["status"], "kept");
  EXPECT_EQ(m["total"]["num_quads"], 120);
  EXPECT_EQ(m["total"]["target_faces"], 120);
  EXPECT_EQ(m["total"]["kept_triangles"], 4);
  EXPECT_EQ(m["total"]["pure_quad"], false);
  EXPECT_EQ(m["total"]["euler_output"], 4);

  // Again: every component's stages come from the cache (own keys per component).
  const pipeline::RunResult again = pipeline::run_pipeline(cfg, registry, {});
  for (const auto& comp : again.components)
    for (const auto& s : comp.stages) EXPECT_TRUE(s.cached) << comp.index << " " << s.stage;
  EXPECT_NE(again.components[0].stages[0].key, again.components[1].stages[0].key);

  // Dropping the small part: a pure quad output, the drop reported.
  o.set.push_back("stages.load.small_components=drop");
  const pipeline::Config drop = pipeline::builtin_default_config(registry, o);
  const pipeline::RunResult d = pipeline::run_pipeline(drop, registry, {});
  EXPECT_EQ(d.components[2].status, "dropped");
  const Census cd = census(dir / "out/assembly_quads.obj");
  EXPECT_EQ(cd.quads, 120);
  EXPECT_EQ(cd.triangles, 0);
  EXPECT_EQ(d.merged_metrics["total"]["pure_quad"], true);
}
