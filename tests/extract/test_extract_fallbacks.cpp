// Fallbacks and failure reports of stage `extract` (design/QUANTIZE_EXTRACT.md section 7): a fold
// inside one grid cell is traced through, holes are detected and named, a failed extraction writes
// the partial mesh beside a report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/error.h"
#include "core/mesh_io.h"
#include "extract/extract_quads.h"
#include "tests/extract/extract_test_util.h"
#include "tests/support/igm_generators.h"

namespace rsp::testing {
namespace {

using extract::extract_quad_mesh;
using extract::ExtractOptions;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The fold of test_extract_synthetic (vertex (5,6) of a 12 x 12 mesh pushed across u = 1) sits in
// grid cell [0,1] x [1,2]; randomized charts must not change the fold handling.
TEST(ExtractFallback, FoldInsideOneCellWithRandomChartsStillGivesTheGrid) {
  auto igm = make_planar_grid_igm(12, 3, 0.0);
  move_vertex_uv(igm, 6 * 13 + 5, -0.35, 0.0);
  randomize_charts(igm, 21);
  const auto r = extract_quad_mesh(igm);
  EXPECT_EQ(r.report.num_faces_negative, 2);  // the two triangles on the far side of the moved vertex
  EXPECT_GT(r.report.num_traces_through_folds, 0);
  EXPECT_EQ(r.report.num_holes, 0);
  EXPECT_EQ(r.mesh.num_quads(), 9);
  const auto c = extract::check_quad_mesh(r.mesh);
  EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
  EXPECT_EQ(c.euler_characteristic, 1);
  EXPECT_EQ(canonical_quads(r.mesh), canonical_quads(extract_quad_mesh(make_planar_grid_igm(12, 3, 0.0)).mesh));
  // The strict check reports the same fold.
  ExtractOptions strict;
  strict.allow_folds = false;
  try {
    extract_quad_mesh(igm, strict);
    FAIL() << "strict mode accepted a fold";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("fold: 2 uv triangles are negatively oriented"), std::string::npos)
        << e.what();
  }
}

TEST(ExtractFallback, HolesAreDetectedAndThePartialMeshIsWritten) {
  // uv = 2.5 (x, y): the boundary u = 2.5 is no iso-line, so the walks along it are not quads and
  // are rejected: the 2 x 2 accepted quads are surrounded by a hole.
  auto igm = make_planar_grid_igm(5, 1, 0.0);
  for (auto& p : igm.corner_uv) p *= 2.5;
  ExtractOptions o;
  o.failure_output_prefix = ::testing::TempDir() + "/holes";
  try {
    extract_quad_mesh(igm, o);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("holes_partial.obj"), std::string::npos) << e.what();
  }
  const std::string report = slurp(o.failure_output_prefix + "_report.txt");
  EXPECT_NE(report.find("holes 1,"), std::string::npos) << report;
  EXPECT_NE(report.find("error: 1 holes (output boundary loops off the input boundary; first: 8 edges"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("faces rejected"), std::string::npos) << report;
  // The partial mesh holds the 4 accepted quads over the 3 x 3 grid points u, v in {0, 1, 2}.
  core::ReadReport rr;
  const core::Mesh partial = core::read_mesh(o.failure_output_prefix + "_partial.obj", &rr);
  EXPECT_EQ(rr.faces_read, 4);
  EXPECT_EQ(rr.polygons_triangulated, 4);
  EXPECT_EQ(partial.num_vertices(), 9);
  EXPECT_NEAR(partial.vertices.col(0).maxCoeff(), 0.8, 1e-12);  // u = 2 at x = 2 / 2.5
}


// Folds that cover grid points (section 7 level 3): the grid points duplicated by the fold are
// merged by re-triangulating the fold region in uv; the result is the unfolded grid.
TEST(ExtractFallback, FoldCoveringAVertexGridPointIsRepaired) {
  // Vertex (5, 5) at uv (1.25, 1.25) pushed to (0.8, 0.8): the folded triangles cover grid point
  // (1, 1), which is mesh vertex (4, 4).
  const auto ref = extract_quad_mesh(make_planar_grid_igm(12, 3, 0.0));
  for (std::uint32_t seed : {0u, 5u}) {
    auto igm = make_planar_grid_igm(12, 3, 0.0);
    move_vertex_uv(igm, 5 * 13 + 5, -0.45, -0.45);
    if (seed) randomize_charts(igm, seed);
    const auto r = extract_quad_mesh(igm);
    EXPECT_EQ(r.report.num_fold_regions_repaired, 1);
    EXPECT_GE(r.report.num_fold_faces_replaced, 6);
    EXPECT_EQ(r.report.num_faces_negative, 0) << "the census is that of the repaired map";
    EXPECT_EQ(r.mesh.num_quads(), 9);
    const auto c = extract::check_quad_mesh(r.mesh);
    EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
    EXPECT_EQ(c.euler_characteristic, 1);
    EXPECT_EQ(c.num_boundary_loops, 1);
    EXPECT_EQ(canonical_quads(r.mesh), canonical_quads(ref.mesh)) << "seed " << seed;
    // Mesh-vertex sources refer to the input map's vertex ids (the repaired map renumbers them):
    // 15 of the 16 grid points on mesh vertices ((4,4) was inside the region and was dropped).
    int sourced = 0;
    for (int v = 0; v < r.mesh.num_vertices(); ++v) {
      const int src = r.mesh.vertex_source[v];
      if (src < 0) continue;
      ++sourced;
      EXPECT_NEAR((r.mesh.vertices.row(v) - igm.mesh.vertices.row(src)).norm(), 0.0, 1e-15);
    }
    EXPECT_EQ(sourced, 15);
  }
  // The strict check reports the fold.
  auto igm = make_planar_grid_igm(12, 3, 0.0);
  move_vertex_uv(igm, 5 * 13 + 5, -0.45, -0.45);
  ExtractOptions strict;
  strict.allow_folds = false;
  try {
    extract_quad_mesh(igm, strict);
    FAIL() << "strict mode accepted a fold";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("uv triangles are negatively oriented"), std::string::npos) << e.what();
  }
}

TEST(ExtractFallback, FoldCoveringGridPointsOnACurvedSurfaceIsRepairedOntoTheSurface) {
  // 12 x 12 mesh bent into a cylinder patch z = 0.3 sin(x), uv = 6 (x, y) (grid points on the even
  // mesh vertices); vertex (7, 6) at uv (3.5, 3) pushed by (-0.8, 0.35) to (2.7, 3.35): its fold
  // covers grid point (3, 3). Repaired grid points are projected back onto the bent triangles.
  auto make = [] {
    auto igm = make_planar_grid_igm(12, 6, 0.0);
    for (int v = 0; v < igm.mesh.num_vertices(); ++v) igm.mesh.vertices(v, 2) = 0.3 * std::sin(igm.mesh.vertices(v, 0));
    return igm;
  };
  const auto ref = extract_quad_mesh(make());
  auto igm = make();
  move_vertex_uv(igm, 6 * 13 + 7, -0.8, 0.35);
  ExtractOptions no_repair;
  no_repair.repair_folds = false;
  EXPECT_THROW(extract_quad_mesh(igm, no_repair), core::Error);
  const auto r = extract_quad_mesh(igm);
  EXPECT_EQ(r.report.num_fold_regions_repaired, 1);
  EXPECT_EQ(r.mesh.num_quads(), 36);
  EXPECT_EQ(r.mesh.num_vertices(), 49);
  const auto c = extract::check_quad_mesh(r.mesh);
  EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
  EXPECT_EQ(valence_histogram(c, false), (std::map<int, int>{{4, 25}}));
  // Every vertex is on the surface z = 0.3 sin(x) up to the chord error of the input triangles,
  // and the quads away from the fold are those of the unfolded map.
  const auto ref_quads = canonical_quads(ref.mesh), quads = canonical_quads(r.mesh);
  std::vector<std::array<long long, 12>> common;
  std::set_intersection(ref_quads.begin(), ref_quads.end(), quads.begin(), quads.end(), std::back_inserter(common));
  EXPECT_GE(common.size(), 30u);
  double max_dev = 0.0;
  for (int v = 0; v < r.mesh.num_vertices(); ++v)
    max_dev = std::max(max_dev, std::abs(r.mesh.vertices(v, 2) - 0.3 * std::sin(r.mesh.vertices(v, 0))));
  EXPECT_LT(max_dev, 2e-3);
}

}  // namespace
}  // namespace rsp::testing
