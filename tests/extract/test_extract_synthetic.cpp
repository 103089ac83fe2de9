// Synthetic integer-grid maps with exact expected answers (design/QUANTIZE_EXTRACT.md 8.2).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>

#include "core/error.h"
#include "core/halfedge.h"
#include "extract/extract_quads.h"
#include "tests/extract/extract_test_util.h"
#include "tests/support/igm_generators.h"

namespace rsp::testing {
namespace {

using extract::check_quad_mesh;
using extract::extract_quad_mesh;
using extract::ExtractOptions;
using extract::QuadMeshCheck;

// Invariants of every valid output (8.1) that do not depend on the case.
void expect_valid(const extract::ExtractResult& r, int chi, int boundary_loops) {
  const QuadMeshCheck c = check_quad_mesh(r.mesh);
  EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
  EXPECT_EQ(c.num_isolated_vertices, 0);
  EXPECT_EQ(c.euler_characteristic, chi);
  EXPECT_EQ(c.num_boundary_loops, boundary_loops);
  EXPECT_EQ(r.report.num_faces_rejected, 0);
  EXPECT_NEAR(r.report.uv_area, r.mesh.num_quads(), 1e-9);
}

TEST(ExtractPlanar, ScaleSquaredQuadsAllInteriorValence4) {
  for (int scale : {1, 3, 5}) {
    const auto igm = make_planar_grid_igm(7, scale, 0.3);
    const auto r = extract_quad_mesh(igm);
    EXPECT_EQ(r.mesh.num_quads(), scale * scale);
    EXPECT_EQ(r.mesh.num_vertices(), (scale + 1) * (scale + 1));
    expect_valid(r, 1, 1);
    const QuadMeshCheck c = check_quad_mesh(r.mesh);
    const auto interior = valence_histogram(c, false), boundary = valence_histogram(c, true);
    if (scale > 1) {
      EXPECT_EQ(interior, (std::map<int, int>{{4, (scale - 1) * (scale - 1)}}));
    }
    EXPECT_EQ(boundary.at(2), 4);  // the 4 corners
    if (scale > 1) {
      EXPECT_EQ(boundary.at(3), 4 * (scale - 1));
    }
    // Vertices on the unit square: uv / scale reproduces the lattice.
    std::set<std::pair<long, long>> lattice;
    for (int v = 0; v < r.mesh.num_vertices(); ++v)
      lattice.insert({std::lround(r.mesh.vertices(v, 0) * scale), std::lround(r.mesh.vertices(v, 1) * scale)});
    EXPECT_EQ(static_cast<int>(lattice.size()), (scale + 1) * (scale + 1));
    // Every quad is ccw (+z normal) with edge length 1/scale.
    for (const auto& q : r.mesh.quads) {
      const Eigen::Vector3d a = r.mesh.vertices.row(q[0]), b = r.mesh.vertices.row(q[1]), d = r.mesh.vertices.row(q[3]);
      EXPECT_NEAR((b - a).norm(), 1.0 / scale, 1e-12);
      EXPECT_GT((b - a).cross(d - a).z(), 0.0);
    }
  }
}

TEST(ExtractPlanar, GridPointsOnMeshVerticesAndEdges) {
  // scale = n: every mesh vertex is a grid point, grid edges run along mesh edges.
  // scale = 2n: grid points also at edge midpoints and on the diagonals (edge interiors).
  for (int scale : {6, 12}) {
    const auto igm = make_planar_grid_igm(6, scale, 0.0);
    const auto r = extract_quad_mesh(igm);
    EXPECT_EQ(r.mesh.num_quads(), scale * scale);
    expect_valid(r, 1, 1);
    EXPECT_EQ(r.report.grid_vertices_on_vertex, 49);
    if (scale == 6) {
      EXPECT_EQ(r.report.grid_vertices_on_edge, 0);
      EXPECT_EQ(r.report.grid_vertices_on_face, 0);
    } else {
      EXPECT_EQ(r.report.grid_vertices_on_edge, (scale + 1) * (scale + 1) - 49);  // midpoints + diagonal centres
      EXPECT_EQ(r.report.grid_vertices_on_face, 0);
    }
  }
}

TEST(ExtractPlanar, RandomChartsGiveIdenticalMesh) {
  const auto ref = extract_quad_mesh(make_planar_grid_igm(7, 5, 0.3));
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    auto igm = make_planar_grid_igm(7, 5, 0.3);
    randomize_charts(igm, seed);
    int rotated = 0;
    for (const auto& t : igm.edge_transition) rotated += t.rotation != 0;
    ASSERT_GT(rotated, 50);  // the charts really differ
    const auto r = extract_quad_mesh(igm);
    EXPECT_EQ(canonical_quads(r.mesh), canonical_quads(ref.mesh));
  }
}

TEST(ExtractPlanar, UvNoiseGivesIdenticalMesh) {
  for (int scale : {5, 7}) {  // 7: every mesh vertex is a grid point, noise moves it off
    const auto ref = extract_quad_mesh(make_planar_grid_igm(7, scale, scale == 7 ? 0.0 : 0.3));
    auto igm = make_planar_grid_igm(7, scale, scale == 7 ? 0.0 : 0.3);
    randomize_charts(igm, 11);
    add_uv_noise(igm, 1e-12, 5);
    const auto r = extract_quad_mesh(igm);
    EXPECT_GT(r.report.max_corner_shift, 0.0);
    EXPECT_LT(r.report.max_corner_shift, 1e-11);
    EXPECT_EQ(canonical_quads(r.mesh), canonical_quads(ref.mesh));
  }
}

TEST(ExtractPlanar, FeatureCurveBecomesQuadEdgeChain) {
  auto igm = make_planar_grid_igm(8, 4, 0.0);
  core::HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  int marked = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h = topo.edge_h0(e);
    if (std::abs(igm.mesh.vertices(topo.from(h), 0) - 0.5) < 1e-12 &&
        std::abs(igm.mesh.vertices(topo.to(h), 0) - 0.5) < 1e-12) {
      igm.edge_feature[e] = 1;
      ++marked;
    }
  }
  ASSERT_EQ(marked, 8);
  const auto r = extract_quad_mesh(igm);
  EXPECT_EQ(r.mesh.num_quads(), 16);
  int on_line = 0, boundary = 0;
  std::map<int, int> degree;
  for (const auto& e : r.mesh.feature_edges) {
    const bool a = std::abs(r.mesh.vertices(e[0], 0) - 0.5) < 1e-12, b = std::abs(r.mesh.vertices(e[1], 0) - 0.5) < 1e-12;
    if (a && b) {
      ++on_line;
      ++degree[e[0]];
      ++degree[e[1]];
    } else {
      ++boundary;
    }
  }
  EXPECT_EQ(on_line, 4);     // the curve x = 0.5 is covered by a chain of 4 quad edges
  EXPECT_EQ(boundary, 16);   // boundary edges are features too
  int ends = 0;
  for (const auto& [v, d] : degree) {
    EXPECT_LE(d, 2);
    ends += d == 1;
  }
  EXPECT_EQ(ends, 2);  // a single open chain
}

TEST(ExtractTorus, ABQuadsChiZero) {
  for (auto [a, b] : {std::pair<int, int>{4, 3}, {6, 5}}) {
    auto igm = make_torus_igm(12, 8, a, b);
    int translations = 0;
    for (const auto& t : igm.edge_transition) translations += (t.tu != 0 || t.tv != 0);
    ASSERT_GT(translations, 0);
    const auto r = extract_quad_mesh(igm);
    EXPECT_EQ(r.mesh.num_quads(), a * b);
    expect_valid(r, 0, 0);
    const QuadMeshCheck c = check_quad_mesh(r.mesh);
    EXPECT_EQ(valence_histogram(c, false), (std::map<int, int>{{4, a * b}}));
    // The same with random charts (rotations + translations across every edge).
    randomize_charts(igm, 7);
    EXPECT_EQ(canonical_quads(extract_quad_mesh(igm).mesh), canonical_quads(r.mesh));
  }
}

TEST(ExtractCube, SixNSquaredQuadsEightValence3) {
  for (auto [n_mesh, scale] : {std::pair<int, int>{3, 2}, {4, 4}, {2, 5}}) {
    auto igm = make_cube_igm(n_mesh, scale);
    int rotations = 0;
    for (const auto& t : igm.edge_transition) rotations += t.rotation != 0;
    ASSERT_GT(rotations, 0);
    const auto r = extract_quad_mesh(igm);
    EXPECT_EQ(r.mesh.num_quads(), 6 * scale * scale);
    expect_valid(r, 2, 0);
    EXPECT_EQ(r.report.num_cones, 8);
    const QuadMeshCheck c = check_quad_mesh(r.mesh);
    EXPECT_EQ(valence_histogram(c, false), (std::map<int, int>{{3, 8}, {4, 6 * scale * scale - 6}}));
    // The valence-3 vertices sit on the cube corners, and the 12 cube edges are feature chains.
    for (int v = 0; v < r.mesh.num_vertices(); ++v)
      if (c.valence[v] == 3) {
        EXPECT_GE(r.mesh.vertex_source[v], 0);
        EXPECT_NEAR(r.mesh.vertices.row(v).cwiseAbs().minCoeff(), 1.0, 1e-12);
      }
    EXPECT_EQ(static_cast<int>(r.mesh.feature_edges.size()), 12 * scale);
    randomize_charts(igm, 3);
    EXPECT_EQ(canonical_quads(extract_quad_mesh(igm).mesh), canonical_quads(r.mesh));
  }
}

// Planar 12 x 12 mesh, uv = 3 (x, y): mesh vertex uv spacing 0.25. Vertex (5, 6) at uv (1.25, 1.5) is
// pushed to (0.9, 1.5), across the grid line u = 1: a fold that no grid point lies in, but which
// the grid edge (1,1)-(1,2) must cross.
quantize::IntegerGridMap folded_grid() {
  auto igm = make_planar_grid_igm(12, 3, 0.0);
  move_vertex_uv(igm, 6 * 13 + 5, -0.35, 0.0);
  return igm;
}

TEST(ExtractFold, FoldTolerantPathGivesValidMesh) {
  const auto igm = folded_grid();
  const auto r = extract_quad_mesh(igm);
  EXPECT_GT(r.report.num_faces_negative, 0);
  EXPECT_GT(r.report.num_traces_through_folds, 0);
  EXPECT_EQ(r.mesh.num_quads(), 9);
  expect_valid(r, 1, 1);
  EXPECT_EQ(canonical_quads(r.mesh), canonical_quads(extract_quad_mesh(make_planar_grid_igm(12, 3, 0.0)).mesh));
}

TEST(ExtractFold, StrictModeReportsTheFold) {
  ExtractOptions strict;
  strict.allow_folds = false;
  try {
    extract_quad_mesh(folded_grid(), strict);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("negatively oriented"), std::string::npos) << e.what();
  }
}

TEST(ExtractFold, FoldOverGridPointWithoutRepairFailsClearlyAndWritesPartialReport) {
  // Vertex (5, 5) at uv (1.25, 1.25) pushed to (0.8, 0.8): folded triangles cover grid point (1, 1).
  // With the fold repair off, the fold-tolerant tracing alone cannot handle it.
  auto igm = make_planar_grid_igm(12, 3, 0.0);
  move_vertex_uv(igm, 5 * 13 + 5, -0.45, -0.45);
  ExtractOptions o;
  o.repair_folds = false;
  o.failure_output_prefix = ::testing::TempDir() + "/fold_fail";
  try {
    extract_quad_mesh(igm, o);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("contains grid point (1, 1)"), std::string::npos) << e.what();
  }
  std::ifstream report(o.failure_output_prefix + "_report.txt");
  ASSERT_TRUE(report.good());
  std::string first;
  std::getline(report, first);
  EXPECT_EQ(first, "status: failed");
}

TEST(ExtractErrors, NonIntegerTranslationIsRejected) {
  auto igm = make_torus_igm(12, 8, 4, 3);
  // Shift one face chart by half a cell: its transitions cannot be integer any more.
  for (int c = 0; c < 3; ++c) igm.corner_uv[c] += Eigen::Vector2d(0.5, 0.0);
  try {
    extract_quad_mesh(igm);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("does not map the uvs"), std::string::npos) << e.what();
  }
}

TEST(ExtractErrors, WrongConeIndexIsReported) {
  auto igm = make_cube_igm(2, 2);
  igm.vertex_index_quarters[0] = 0;  // a cube corner declared regular
  try {
    extract_quad_mesh(igm);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("cone index 0"), std::string::npos) << e.what();
  }
}

TEST(ExtractErrors, WrongBoundaryCornerIndexIsReported) {
  auto igm = make_planar_grid_igm(4, 2, 0.0);
  ASSERT_EQ(igm.vertex_index_quarters[0], 1);
  igm.vertex_index_quarters[0] = 0;  // a square corner (uv angle pi/2) declared a straight boundary
  try {
    extract_quad_mesh(igm);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("mesh vertex 0 has 2 outgoing directions but its cone index 0/4 requires 3 "
                                         "(boundary vertex)"),
              std::string::npos)
        << e.what();
  }
}

TEST(ExtractErrors, BoundaryOffTheGridFailsInsteadOfHoles) {
  // uv = 2.5 (x, y): the boundary u = 2.5 is not an iso-line; partial cells cannot be quads.
  auto igm = make_planar_grid_igm(5, 1, 0.0);
  for (auto& p : igm.corner_uv) p *= 2.5;
  try {
    extract_quad_mesh(igm);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("no valid quad mesh"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::testing
