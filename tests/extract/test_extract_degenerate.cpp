// Degenerate (zero-area, not flipped) uv triangles in an otherwise valid integer-grid map
// (design/QUANTIZE_EXTRACT.md 2.3, 2.6, 2.8): grid points on the collapsed line, grid edges
// through and along it. Long output boundary loops.
#include <gtest/gtest.h>

#include "core/error.h"
#include "extract/extract_quads.h"
#include "tests/extract/extract_test_util.h"
#include "tests/support/igm_generators.h"

namespace rsp::testing {
namespace {

using extract::check_quad_mesh;
using extract::extract_quad_mesh;
using extract::QuadMeshCheck;

// Planar n x n mesh of [0,1]^2 with uv = scale (x, y); mesh vertex (i, j) has id j (n + 1) + i.
// Collapses triangle ((i,j), (i+1,j), (i+1,j+1)) by moving (i,j) onto its opposite edge x = (i+1)/n
// at height y = (j + t)/n (0 < t < 1): a cap whose middle corner is the moved vertex.
void collapse_onto_right_edge(quantize::IntegerGridMap& igm, int n, int scale, int i, int j, double t) {
  const double h = static_cast<double>(scale) / n;
  move_vertex_uv(igm, j * (n + 1) + i, h, t * h);
}

void expect_grid_result(const extract::ExtractResult& r, int scale) {
  EXPECT_EQ(r.mesh.num_quads(), scale * scale);
  EXPECT_EQ(r.mesh.num_vertices(), (scale + 1) * (scale + 1));
  EXPECT_EQ(r.report.num_faces_rejected, 0);
  EXPECT_NEAR(r.report.uv_area, scale * scale, 1e-9);
  const QuadMeshCheck c = check_quad_mesh(r.mesh);
  EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
  EXPECT_EQ(c.num_isolated_vertices, 0);
  EXPECT_EQ(c.euler_characteristic, 1);
  EXPECT_EQ(c.num_boundary_loops, 1);
  EXPECT_EQ(valence_histogram(c, false), (std::map<int, int>{{4, (scale - 1) * (scale - 1)}}));
  EXPECT_EQ(valence_histogram(c, true), (std::map<int, int>{{2, 4}, {3, 4 * (scale - 1)}}));
}

TEST(ExtractDegenerate, CollapsedTrianglesWithGridPointsGiveTheFullGrid) {
  // 6 x 6 mesh, scale 12: mesh vertices on even uv, edge midpoints on grid points. The moved
  // vertices are not in each other's collapsed triangles.
  const int n = 6, scale = 12;
  auto igm = make_planar_grid_igm(n, scale, 0.0);
  // (1,1) -> uv (4, 3): a grid point in the middle of the collapsed triangle (straight sector).
  collapse_onto_right_edge(igm, n, scale, 1, 1, 0.5);
  // (3,3) -> uv (8, 6.5): grid point (8, 7) lies on the long edge and on a short edge of the cap.
  collapse_onto_right_edge(igm, n, scale, 3, 3, 0.25);
  // (1,4) -> uv (4, 8.75): the cap line u = 4 holds grid points at its ends and at (4, 9) inside.
  collapse_onto_right_edge(igm, n, scale, 1, 4, 0.375);
  const auto r = extract_quad_mesh(igm);
  EXPECT_EQ(r.report.num_faces_degenerate, 3);
  EXPECT_EQ(r.report.num_faces_negative, 0);
  expect_grid_result(r, scale);
  // One grid vertex per lattice point (none duplicated by the collapsed triangles).
  EXPECT_EQ(r.report.grid_vertices_on_vertex + r.report.grid_vertices_on_edge + r.report.grid_vertices_on_face, 169);

  // The same map in random charts: identical quads (transitions across the collapsed triangles).
  for (std::uint32_t seed : {4u, 9u}) {
    auto rotated = igm;
    randomize_charts(rotated, seed);
    const auto rr = extract_quad_mesh(rotated);
    EXPECT_EQ(rr.report.num_faces_degenerate, 3);  // integer-valued uvs: charts change nothing exactly
    EXPECT_EQ(canonical_quads(rr.mesh), canonical_quads(r.mesh)) << "seed " << seed;
  }
}

TEST(ExtractDegenerate, CollapsedTrianglesOffTheGridLinesAreCrossed) {
  // 7 x 7 mesh, scale 5: caps off the grid lines (u = 15/7, 25/7, 30/7) that grid edges cross.
  const int n = 7, scale = 5;
  auto igm = make_planar_grid_igm(n, scale, 0.0);
  collapse_onto_right_edge(igm, n, scale, 2, 3, 0.3);
  collapse_onto_right_edge(igm, n, scale, 4, 1, 0.6);
  collapse_onto_right_edge(igm, n, scale, 5, 5, 0.45);
  const auto r = extract_quad_mesh(igm);
  EXPECT_EQ(r.report.num_faces_degenerate, 3);
  expect_grid_result(r, scale);
  auto rotated = igm;
  randomize_charts(rotated, 17);
  EXPECT_EQ(canonical_quads(extract_quad_mesh(rotated).mesh), canonical_quads(r.mesh));
}

TEST(ExtractDegenerate, AdjacentCollapsedTrianglesOnOneGridLine) {
  // Vertices (1,1) and (1,2) both pushed onto the line x = 2/4 (uv u = 4 at scale 8): their two
  // caps and the triangle (1,1), (2,2), (1,2) between them (now (4,3), (4,4), (4,5)) collapse onto
  // the same grid line u = 4; mesh vertex (2, 2) is a grid point in the middle of the third one.
  const int n = 4, scale = 8;
  auto igm = make_planar_grid_igm(n, scale, 0.0);
  collapse_onto_right_edge(igm, n, scale, 1, 1, 0.5);
  collapse_onto_right_edge(igm, n, scale, 1, 2, 0.5);
  const auto r = extract_quad_mesh(igm);
  EXPECT_EQ(r.report.num_faces_degenerate, 3);
  expect_grid_result(r, scale);
}

TEST(ExtractDegenerate, ZeroLengthEdgeOnAGridPointFailsClearly) {
  // Vertex (1,1) moved onto vertex (2,1): two triangles collapse to a segment with equal corners.
  const int n = 4, scale = 8;
  auto igm = make_planar_grid_igm(n, scale, 0.0);
  move_vertex_uv(igm, 1 * (n + 1) + 1, 2.0, 0.0);
  try {
    extract_quad_mesh(igm);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("has two equal corners (a zero-length uv edge) and touches a grid point"),
              std::string::npos)
        << e.what();
  }
}

TEST(ExtractBoundary, BoundaryLoopLongerThan256GridEdges) {
  // Scale 70: one output boundary loop of 280 grid edges (the walk used to stop at 256 edges).
  const auto r = extract_quad_mesh(make_planar_grid_igm(6, 70, 0.2));
  EXPECT_EQ(r.mesh.num_quads(), 4900);
  EXPECT_EQ(r.report.num_output_boundary_loops, 1);
  EXPECT_EQ(r.report.num_faces_rejected, 0);
  const QuadMeshCheck c = check_quad_mesh(r.mesh);
  EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
  EXPECT_EQ(valence_histogram(c, true), (std::map<int, int>{{2, 4}, {3, 4 * 69}}));
}

}  // namespace
}  // namespace rsp::testing
