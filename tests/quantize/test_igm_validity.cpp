// Validity checker of integer-grid maps (QUANTIZE_EXTRACT.md 8.1 "IGM").
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/halfedge.h"
#include "quantize/disk_charts.h"
#include "quantize/igm_assemble.h"
#include "quantize/igm_validity.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

// Exact IGM from a seamless map whose translations, cones and features are already integer.
IntegerGridMap igm_from(const SeamlessMap& m) {
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  return assemble_integer_grid_map(m.mesh, topo, m.corner_uv, m.edge_rotation, m.edge_feature,
                                   m.vertex_index_quarters, 1e-9);
}

TEST(IgmValidity, IntegerGridIsValidWithExpectedQuadCount) {
  const IntegerGridMap igm = igm_from(testing::make_grid_seamless_map(4, 3, 4.0, 3.0, 1.0));
  const IgmValidity v = check_integer_grid_map(igm);
  EXPECT_TRUE(v.valid) << v.summary();
  EXPECT_EQ(v.expected_quads, 12);
  EXPECT_LT(v.uv_area_deviation, 1e-12);
}

TEST(IgmValidity, CubeTorusAndFeatureGridAreValid) {
  const IgmValidity cube = check_integer_grid_map(
      igm_from(testing::make_box_seamless_map(4, Eigen::Vector3d(1, 1, 1), 2.0, true)));
  EXPECT_TRUE(cube.valid) << cube.summary();
  EXPECT_EQ(cube.expected_quads, 6 * 16);  // each box face is 4 x 4 uv units
  const IgmValidity torus = check_integer_grid_map(igm_from(testing::make_flat_torus_seamless_map(6, 8, 3, 4, 1.0)));
  EXPECT_TRUE(torus.valid) << torus.summary();
  EXPECT_EQ(torus.expected_quads, 12);
  const IgmValidity feat = check_integer_grid_map(igm_from(testing::make_grid_seamless_map(4, 4, 4, 4, 1.0, 0, 0, 2)));
  EXPECT_TRUE(feat.valid) << feat.summary();
}

TEST(IgmValidity, DetectsEachKindOfDefect) {
  const IntegerGridMap good = igm_from(testing::make_grid_seamless_map(4, 4, 4.0, 4.0, 1.0));
  const core::HalfedgeMesh topo(good.mesh.triangles, good.mesh.num_vertices());
  {  // flipped triangle: swap two corners of face 5
    IntegerGridMap m = good;
    std::swap(m.corner_uv[15], m.corner_uv[16]);
    const IgmValidity v = check_integer_grid_map(m);
    EXPECT_FALSE(v.valid);
    EXPECT_GE(v.num_negative_faces, 1);
  }
  {  // whole map shifted by 1/2: cones and boundary off the integers
    IntegerGridMap m = good;
    for (auto& p : m.corner_uv) p += Eigen::Vector2d(0.5, 0.5);
    const IgmValidity v = check_integer_grid_map(m);
    EXPECT_FALSE(v.valid);
    EXPECT_EQ(v.num_non_integer_cones, 4);
    EXPECT_EQ(v.num_non_integer_features, 16);  // all boundary edges of the 4 x 4 grid
    EXPECT_EQ(v.num_inexact_transitions, 0);
  }
  {  // wrong translation on one interior edge
    IntegerGridMap m = good;
    int e = 0;
    while (topo.is_boundary_edge(e)) ++e;
    m.edge_transition[e].tu += 1;
    const IgmValidity v = check_integer_grid_map(m);
    EXPECT_FALSE(v.valid);
    EXPECT_EQ(v.num_inexact_transitions, 1);
  }
  {  // one interior corner moved off by 1e-9: seamlessness must be exact
    IntegerGridMap m = good;
    int c = 0;
    while (topo.is_boundary_vertex(topo.from(c))) ++c;
    m.corner_uv[c].x() += 1e-9;
    const IgmValidity v = check_integer_grid_map(m);
    EXPECT_FALSE(v.valid);
    EXPECT_GE(v.num_inexact_transitions, 1);
  }
  {  // cone index disagreeing with the uv angle sum
    IntegerGridMap m = good;
    int v0 = 0;
    while (topo.is_boundary_vertex(v0)) ++v0;
    m.vertex_index_quarters[v0] = 1;
    const IgmValidity v = check_integer_grid_map(m);
    EXPECT_FALSE(v.valid);
    EXPECT_EQ(v.num_bad_angle_sums, 1);
  }
}

TEST(IgmValidity, NonIntegerTranslationsAreRejectedByAssembly) {
  const SeamlessMap m = testing::make_flat_torus_seamless_map(5, 5, 2.5, 3.0, 1.0);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  EXPECT_THROW(assemble_integer_grid_map(m.mesh, topo, m.corner_uv, m.edge_rotation, m.edge_feature,
                                         m.vertex_index_quarters, 1e-6),
               core::Error);
}

TEST(DiskCharts, RandomChartsAreGluedAlongATree) {
  const SeamlessMap m = testing::make_grid_seamless_map(5, 4, 1.0, 1.0, 2.7, 11, 0.3);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  const DiskCharts d = build_disk_charts(m, topo);
  EXPECT_LT(d.max_seam_residual, 1e-12);
  EXPECT_EQ(d.num_cut_edges, 0);  // a planar disk needs no cut
  EXPECT_EQ(d.num_disk_vertices, m.mesh.num_vertices());
  // the torus needs the two period loops: every non-tree edge is cut, pruned to V = 1 + cut arcs
  const SeamlessMap t = testing::make_flat_torus_seamless_map(6, 5, 2.0, 1.5, 1.0);
  const core::HalfedgeMesh tt(t.mesh.triangles, t.mesh.num_vertices());
  const DiskCharts dt = build_disk_charts(t, tt);
  EXPECT_GT(dt.num_cut_edges, 0);
  EXPECT_GT(dt.num_disk_vertices, t.mesh.num_vertices());
}

}  // namespace
}  // namespace rsp::quantize
