// Close cone pairs whose offsets the rounding fixes first (issue 5, 1k targets; cone_offsets.h) and
// the rule's effect on a synthetic map (quantize.cone_offset_max_distance).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/halfedge.h"
#include "quantize/cone_offsets.h"
#include "quantize/disk_charts.h"
#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "tests/quantize/seamless_map_of_mesh.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

struct ChartPositions {
  core::HalfedgeMesh topo;
  DiskCharts charts;
  Eigen::VectorXd x;  // 2 per disk vertex
};

ChartPositions positions_of(const SeamlessMap& m) {
  ChartPositions c{core::HalfedgeMesh(m.mesh.triangles, m.mesh.num_vertices()), {}, {}};
  c.charts = build_disk_charts(m, c.topo);
  c.x = Eigen::VectorXd::Zero(2 * c.charts.num_disk_vertices);
  for (int h = 0; h < c.topo.num_halfedges(); ++h) c.x.segment<2>(2 * c.charts.corner_disk_vertex[h]) = c.charts.corner_uv[h];
  return c;
}

// The mesh vertices of the pairs' disk vertices, as sorted vertex pairs.
std::vector<std::pair<int, int>> vertex_pairs(const ChartPositions& c, const std::vector<std::pair<int, int>>& dv_pairs) {
  std::vector<int> vertex_of(c.charts.num_disk_vertices, -1);
  for (int h = 0; h < c.topo.num_halfedges(); ++h) vertex_of[c.charts.corner_disk_vertex[h]] = c.topo.from(h);
  std::vector<std::pair<int, int>> out;
  for (const auto& [a, b] : dv_pairs)
    out.push_back({std::min(vertex_of[a], vertex_of[b]), std::max(vertex_of[a], vertex_of[b])});
  std::sort(out.begin(), out.end());
  return out;
}

TEST(CloseConePairs, RectangleCornersPairAcrossTheShortSidesOnly) {
  // 0.3 x 3 rectangle (1 x 6 cells), corner cones: the short sides are 0.3 apart (inf-norm), the
  // long sides 3, the diagonals 3.
  const SeamlessMap m = testing::make_grid_seamless_map(1, 6, 0.3, 3.0, 1.0);
  const ChartPositions c = positions_of(m);
  std::vector<int> cones;
  for (int v = 0; v < m.mesh.num_vertices(); ++v)
    if (m.vertex_index_quarters[v] != 0) cones.push_back(v);
  ASSERT_EQ(cones.size(), 4u);
  const auto pairs = close_cone_pairs(c.topo, c.charts.edge_cut, c.charts.corner_disk_vertex, m.vertex_index_quarters, c.x, 2.0);
  ASSERT_EQ(pairs.size(), 2u);
  for (const auto& [a, b] : pairs) EXPECT_LT(a, b);
  for (const auto& [va, vb] : vertex_pairs(c, pairs)) {
    EXPECT_NEAR(std::abs(m.mesh.vertices(va, 0) - m.mesh.vertices(vb, 0)), 0.3, 1e-12);
    EXPECT_NEAR(m.mesh.vertices(va, 1), m.mesh.vertices(vb, 1), 1e-12);
  }
  // 3.5 > the long side: all six pairs; 0.25 < the short side: none
  EXPECT_EQ(close_cone_pairs(c.topo, c.charts.edge_cut, c.charts.corner_disk_vertex, m.vertex_index_quarters, c.x, 3.5).size(), 6u);
  EXPECT_TRUE(close_cone_pairs(c.topo, c.charts.edge_cut, c.charts.corner_disk_vertex, m.vertex_index_quarters, c.x, 0.25).empty());
  EXPECT_TRUE(close_cone_pairs(c.topo, c.charts.edge_cut, c.charts.corner_disk_vertex, m.vertex_index_quarters, c.x, 0.0).empty());
}

TEST(CloseConePairs, CutEdgesStopTheFlood) {
  // 3 x 6 cells: no face has two cone corners; every edge cut: the flood stays in the start face
  const SeamlessMap m = testing::make_grid_seamless_map(3, 6, 0.3, 3.0, 1.0);
  const ChartPositions c = positions_of(m);
  EXPECT_EQ(close_cone_pairs(c.topo, c.charts.edge_cut, c.charts.corner_disk_vertex, m.vertex_index_quarters, c.x, 2.0).size(), 2u);
  const std::vector<char> all_cut(c.topo.num_edges(), 1);
  EXPECT_TRUE(close_cone_pairs(c.topo, all_cut, c.charts.corner_disk_vertex, m.vertex_index_quarters, c.x, 3.5).empty());
}

// Box 2 x 2 x 0.1 at ~10 quads (scale ~1.07): the two cones at the ends of each short box edge are
// 0.11 units apart and round onto one grid point; plain rounding (no local repair) needs 9 scale
// steps (test_quantize_greedy.cpp). With their offsets rounded first under the separation check the
// thin side becomes 1 unit and the first scale is valid: 2 (2*2 + 2*1 + 2*1) = 16 quads, the
// smallest valid map.
TEST(QuantizeConeOffsets, CoincidentConesAcrossAThinBoxSideAreSeparatedAtTheFirstScale) {
  const SeamlessMap m = testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 0.05), 1.0);
  QuantizeOptions o;
  o.target_faces = 10;
  o.max_scale_steps = 0;
  o.local_repair = false;  // the offset retry on its own
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  const IgmValidity again = check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces);
  EXPECT_TRUE(again.valid) << again.summary();
  EXPECT_EQ(again.num_non_positive_faces, 0);
  EXPECT_EQ(again.num_non_integer_cones, 0);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_EQ(r.report.num_cones, 8);
  EXPECT_EQ(r.report.num_local_repair_moves, 0);
  // one pair per thin box edge (0.11 units); the other cone pairs are >= 2.1 units apart
  EXPECT_EQ(r.report.num_cone_offset_pairs, 4);
  EXPECT_EQ(r.report.expected_quads, 16);
  EXPECT_EQ(again.expected_quads, 16);
  // without the rule the same first scale fails
  o.cone_offset_max_distance = 0.0;
  try {
    quantize_seamless_map(m, o);
    FAIL() << "expected no valid map at the first scale without the offset retry";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("no valid integer-grid map after 1 scales"), std::string::npos) << e.what();
  }
}

// spot at 1000 quads (52 cones, several -1/4 / +1/4 pairs one or two units apart): rounded one by one
// the cones of a pair moved up to a unit relative to each other and a 2 pi winding moved between a
// cone and its neighbour (session 8: 2005 quads after 2 scale steps). With the offsets of the close
// pairs rounded first the first scale is valid.
const SeamlessMap& spot_map() {
  static const SeamlessMap m = rsp::testing::seamless_map_of_mesh("examples/spot.obj");
  return m;
}

TEST(QuantizeConeOffsets, SpotAt1000QuadsIsValidAtTheFirstScale) {
  QuantizeOptions o;
  o.target_faces = 1000;
  o.max_scale_steps = 0;
  ASSERT_GT(o.cone_offset_max_distance, 0.0);  // the default rounds the close pairs' offsets first
  const QuantizeResult r = quantize_seamless_map(spot_map(), o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  const IgmValidity again = check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces);
  EXPECT_TRUE(again.valid) << again.summary();
  EXPECT_EQ(again.num_non_positive_faces - again.num_collinear_faces, 0);
  EXPECT_EQ(again.num_bad_angle_sums, 0);
  EXPECT_EQ(again.num_non_integer_cones, 0);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_GT(r.report.num_cone_offset_pairs, 0);  // the plain rounding fails (next test): the retry made it
  EXPECT_EQ(r.report.num_cones, 52);
  EXPECT_NEAR(static_cast<double>(r.report.expected_quads), 1000.0, 0.15 * 1000.0);
  EXPECT_EQ(again.expected_quads, r.report.expected_quads);
}

TEST(QuantizeConeOffsets, WithoutTheOffsetsSpotAt1000QuadsFailsAtTheFirstScale) {
  QuantizeOptions o;
  o.target_faces = 1000;
  o.max_scale_steps = 0;
  o.cone_offset_max_distance = 0.0;  // session 8: every cone coordinate rounded on its own
  try {
    quantize_seamless_map(spot_map(), o);
    FAIL() << "expected no valid map at the first scale without the offset rule";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    EXPECT_NE(std::string(e.what()).find("no valid integer-grid map after 1 scales"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::quantize
