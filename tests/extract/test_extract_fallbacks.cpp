// Fallbacks and failure reports of stage `extract` (design/QUANTIZE_EXTRACT.md section 7): a fold
// inside one grid cell is traced through, holes are detected and named, a failed extraction writes
// the partial mesh beside a report.
#include <gtest/gtest.h>

#include <fstream>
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

}  // namespace
}  // namespace rsp::testing
