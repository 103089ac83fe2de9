// uv angle sums, feature-sector feasibility and coincident-cone merging (QUANTIZE_EXTRACT.md 6.2
// tests, 6.3 features, 3.2 singularity separation; issue 5).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/exact_predicates.h"
#include "core/halfedge.h"
#include "quantize/angle_sums.h"
#include "quantize/cone_merge.h"
#include "quantize/feature_sectors.h"
#include "quantize/igm_assemble.h"
#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "core/error.h"
#include "quantize/untangle.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

using Eigen::Vector2d;

int vertex_at(const SeamlessMap& m, double x, double y) {
  for (int v = 0; v < m.mesh.num_vertices(); ++v)
    if (std::abs(m.mesh.vertices(v, 0) - x) < 1e-9 && std::abs(m.mesh.vertices(v, 1) - y) < 1e-9) return v;
  return -1;
}

void move_vertex(SeamlessMap& m, int v, const Vector2d& uv) {
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      if (m.mesh.triangles(f, c) == v) m.corner_uv[3 * f + c] = uv;
}

int count_non_positive(const std::vector<Vector2d>& uv) {
  int n = 0;
  for (size_t f = 0; 3 * f < uv.size(); ++f) n += core::orient2d_sign(uv[3 * f], uv[3 * f + 1], uv[3 * f + 2]) <= 0;
  return n;
}

TEST(AngleSums, FoldFreeGridMatchesTheConeIndicesAndFoldsObeyGaussBonnet) {
  SeamlessMap m = testing::make_grid_seamless_map(6, 6, 6.0, 6.0, 1.0);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  const AngleSumCensus clean = angle_sum_census(topo, m.corner_uv, m.vertex_index_quarters);
  EXPECT_TRUE(clean.bad_vertices.empty());
  EXPECT_LT(clean.max_abs_deviation, 1e-12);
  EXPECT_EQ(clean.num_non_positive_faces, 0);
  // Push the interior vertex (3, 3) across two of its neighbours: with N folded triangles the
  // deviations add up to -2 pi N, and only vertices of folded triangles deviate.
  const int v = vertex_at(m, 3.0, 3.0);
  ASSERT_GE(v, 0);
  move_vertex(m, v, Vector2d(5.4, 3.3));
  const int folded = count_non_positive(m.corner_uv);
  ASSERT_GT(folded, 0);
  const AngleSumCensus c = angle_sum_census(topo, m.corner_uv, m.vertex_index_quarters);
  EXPECT_EQ(c.num_non_positive_faces, folded);
  EXPECT_EQ(c.bad_away_from_folds, 0);
  EXPECT_FALSE(c.bad_vertices.empty());
  EXPECT_EQ(std::accumulate(c.deviation_turns.begin(), c.deviation_turns.end(), 0), -folded);
  const std::vector<double> sums = vertex_angle_sums(topo, m.corner_uv);
  double total = 0.0, expected = 0.0;
  for (int w = 0; w < topo.num_vertices(); ++w) total += sums[w], expected += expected_angle_sum(topo, m.vertex_index_quarters, w);
  EXPECT_NEAR(total - expected, -2.0 * M_PI * folded, 1e-9);
}

TEST(AngleSums, UntanglerGuardCountsFoldFreeVerticesWithAWrongWinding) {
  // A fan of 8 positive triangles whose rim winds twice around the centre (angle sum 4 pi).
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<Vector2d, 3>> ref;
  Eigen::VectorXd x(2 * 9);
  x.segment<2>(0) = Vector2d(0, 0);
  for (int i = 0; i < 8; ++i) {
    const double a = 0.5 * M_PI * i, r = i % 2 ? 2.0 : 1.0;
    x.segment<2>(2 * (i + 1)) = Vector2d(r * std::cos(a), r * std::sin(a));
  }
  for (int i = 0; i < 8; ++i) {
    faces.push_back({0, 1 + i, 1 + (i + 1) % 8});
    ref.push_back({Vector2d(0, 0), Vector2d(1, 0), Vector2d(0, 1)});
  }
  UntangleMesh um = make_untangle_mesh(faces, 9, ref);
  um.corner_vertex.resize(3 * faces.size());
  for (size_t f = 0; f < faces.size(); ++f)
    for (int c = 0; c < 3; ++c) um.corner_vertex[3 * f + c] = faces[f][c];
  um.vertex_expected_sum.assign(9, 0.0);
  um.vertex_expected_sum[0] = 2 * M_PI;  // the centre should be regular
  for (size_t f = 0; f < faces.size(); ++f)  // rim vertices: whatever they have now
    for (int c = 1; c < 3; ++c) {
      const int p = faces[f][c];
      const Vector2d p0 = x.segment<2>(2 * p), e1 = x.segment<2>(2 * faces[f][(c + 1) % 3]) - p0,
                     e2 = x.segment<2>(2 * faces[f][(c + 2) % 3]) - p0;
      um.vertex_expected_sum[p] += std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
    }
  EXPECT_TRUE(non_positive_faces(um, x).empty());
  Eigen::SparseMatrix<double> t(18, 0);
  Eigen::VectorXd y(0);
  const UntangleReport rep = untangle(um, t, x, y);
  EXPECT_EQ(rep.flips_after, 0);
  EXPECT_EQ(rep.wrong_angle_sums_before, 1);
  EXPECT_EQ(rep.wrong_angle_sums_after, 1);
}

TEST(FeatureSectors, GridWithAFeatureLineIsFeasibleAndContradictionsAreNamed) {
  SeamlessMap m = testing::make_grid_seamless_map(4, 4, 4.0, 4.0, 1.0, 0, 0.0, 2);
  FeatureSectorReport r = analyze_feature_sectors(m);
  // 16 boundary vertices + 3 interior vertices on the feature line y = 2
  EXPECT_EQ(r.num_feature_vertices, 19);
  EXPECT_TRUE(r.infeasible.empty()) << (r.messages.empty() ? "" : r.messages.front());
  EXPECT_EQ(r.num_collapsed_sectors, 0);
  // A regular corner (index 0: angle pi) between a u- and a v-line needs an odd number of quarters.
  const int corner = vertex_at(m, 4.0, 4.0);
  // A +1/4 cone on the straight feature line: 3 quarters for two same-axis sectors (>= 2 each).
  const int on_line = vertex_at(m, 2.0, 2.0);
  ASSERT_GE(corner, 0);
  ASSERT_GE(on_line, 0);
  m.vertex_index_quarters[corner] = 0;
  m.vertex_index_quarters[on_line] = 1;
  r = analyze_feature_sectors(m);
  ASSERT_EQ(r.infeasible.size(), 2u);
  std::vector<int> vs = {r.infeasible[0].vertex, r.infeasible[1].vertex};
  std::sort(vs.begin(), vs.end());
  std::vector<int> expect = {corner, on_line};
  std::sort(expect.begin(), expect.end());
  EXPECT_EQ(vs, expect);
  for (const auto& fv : r.infeasible) {
    if (fv.vertex == on_line) {
      EXPECT_EQ(fv.total_quarters, 3);
      ASSERT_EQ(fv.sectors.size(), 2u);
      EXPECT_TRUE(fv.sectors[0].same_axis && fv.sectors[1].same_axis);
      EXPECT_NEAR(fv.sectors[0].uv_angle + fv.sectors[1].uv_angle, 2 * M_PI, 1e-12);
    } else {
      EXPECT_EQ(fv.total_quarters, 2);
      ASSERT_EQ(fv.sectors.size(), 1u);
      EXPECT_FALSE(fv.sectors[0].same_axis);
    }
  }
  ASSERT_FALSE(r.messages.empty());
  EXPECT_NE(r.messages[0].find("vertex "), std::string::npos);
}

TEST(ConeMerge, CancellingConesOnOneGridPointAreCollapsedIntoAValidMap) {
  SeamlessMap m = testing::make_grid_seamless_map(6, 6, 6.0, 6.0, 1.0);
  const int a = vertex_at(m, 3.0, 3.0), b = vertex_at(m, 2.0, 3.0);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  m.vertex_index_quarters[a] = 1;
  m.vertex_index_quarters[b] = -1;
  move_vertex(m, b, Vector2d(3.0, 3.0));  // b rounded onto a's grid point
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  IntegerGridMap igm = assemble_integer_grid_map(m.mesh, topo, m.corner_uv, m.edge_rotation, m.edge_feature,
                                                 m.vertex_index_quarters, 1e-9);
  const IgmValidity before = check_integer_grid_map(igm);
  EXPECT_FALSE(before.valid);
  EXPECT_EQ(before.num_non_positive_faces, 2);
  EXPECT_EQ(before.num_negative_faces, 0);
  const int nf = igm.mesh.num_faces();
  const ConeMergeReport rep = merge_coincident_cones(igm);
  EXPECT_EQ(rep.num_merged, 1);
  EXPECT_EQ(igm.mesh.num_faces(), nf - 2);
  EXPECT_EQ(igm.vertex_index_quarters[a] + igm.vertex_index_quarters[b], 0);
  const IgmValidity after = check_integer_grid_map(igm);
  EXPECT_TRUE(after.valid) << after.summary();
  EXPECT_EQ(after.expected_quads, 36);
  // Two +1/4 cones on one point would make a valence-2 vertex: left alone.
  SeamlessMap same = testing::make_grid_seamless_map(6, 6, 6.0, 6.0, 1.0);
  same.vertex_index_quarters[a] = 1;
  same.vertex_index_quarters[b] = 1;
  move_vertex(same, b, Vector2d(3.0, 3.0));
  IntegerGridMap igm2 = assemble_integer_grid_map(same.mesh, topo, same.corner_uv, same.edge_rotation,
                                                  same.edge_feature, same.vertex_index_quarters, 1e-9);
  const ConeMergeReport rep2 = merge_coincident_cones(igm2);
  EXPECT_EQ(rep2.num_merged, 0);
  EXPECT_EQ(rep2.num_skipped, 1);
  EXPECT_EQ(igm2.mesh.num_faces(), nf);
}

}  // namespace
}  // namespace rsp::quantize

namespace rsp::quantize {
namespace {

// Two parallel feature lines 0.7 units apart (uv y = 0.7 and 1.4): rounded independently both go to
// y = 1 and the strip between them collapses; the result must keep them on integers >= 1 apart at
// the first scale. (Here the greedy re-solve alone also separates them; on fandisk at 1k / 4k quads
// the order rule is what makes the first scale valid, see the quantize census.)
TEST(FeatureOrder, CloseParallelFeatureLinesStayApart) {
  SeamlessMap m = testing::make_grid_seamless_map(8, 8, 8.0, 8.0, 0.35, 0, 0.0, 2);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    if (std::abs(m.mesh.vertices(a, 1) - 4.0) < 1e-12 && std::abs(m.mesh.vertices(b, 1) - 4.0) < 1e-12)
      m.edge_feature[e] = 1;
  }
  QuantizeOptions o;
  o.uv_scale = 1.0;
  o.max_scale_steps = 0;
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  // iso-values of the two lines in the result
  double y2 = -1e9, y3 = -1e9;
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = m.mesh.triangles(f, c);
      const double y = m.mesh.vertices(v, 1);
      if (std::abs(y - 2.0) < 1e-12) y2 = r.igm.corner_uv[3 * f + c].y();
      if (std::abs(y - 4.0) < 1e-12) y3 = r.igm.corner_uv[3 * f + c].y();
    }
  EXPECT_EQ(y2, std::round(y2));
  EXPECT_EQ(y3, std::round(y3));
  EXPECT_GE(y3 - y2, 1.0);
  EXPECT_EQ(r.report.scale_steps, 0);
}

}  // namespace
}  // namespace rsp::quantize
