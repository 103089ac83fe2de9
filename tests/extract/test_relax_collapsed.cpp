// Multi-vertex relaxation of collapsed quads (extract/relax_collapsed.h), the M6 / S22 failure mode:
// cells squeezed onto a sliver (slightly inverted) that no single-vertex move can open.
// 1. The real case: the patch of M6 at 4000 quads around its valence-3 cone (tests/extract/data,
//    MAMBO, Apache-2.0), as extract's one-vertex repair leaves it, with the input triangles there.
// 2. Synthetic: an 8 x 8 grid of quads on the planar unit square; vertices (2..5, 4) of row 4
// pushed just below row 3, so the 3 cells between them and row 3 are collapsed (flipped) and their
// two neighbours in the row inverted.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "extract/fold_repair.h"
#include "extract/quad_metrics.h"
#include "extract/relax_collapsed.h"
#include "extract/untangle_quads.h"
#include "tests/extract/patch_fixture.h"

namespace rsp::testing {
namespace {

using extract::QuadMesh;

constexpr int kN = 8;
int grid_id(int i, int j) { return j * (kN + 1) + i; }

QuadMesh collapsed_row_mesh() {
  QuadMesh qm;
  const double h = 1.0 / kN;
  qm.vertices.resize((kN + 1) * (kN + 1), 3);
  for (int j = 0; j <= kN; ++j)
    for (int i = 0; i <= kN; ++i) qm.vertices.row(grid_id(i, j)) << i * h, j * h, 0.0;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) qm.quads.push_back({grid_id(i, j), grid_id(i + 1, j), grid_id(i + 1, j + 1), grid_id(i, j + 1)});
  for (int i = 2; i <= 5; ++i) qm.vertices(grid_id(i, 4), 1) = 3 * h - 0.02 * h;
  qm.vertex_source.assign(qm.num_vertices(), -1);
  return qm;
}

struct Quality {
  double min_sj = 1.0, max_deviation = 0.0;
  int inverted = 0;  // scaled Jacobian < 0 (a reflex corner; a quad flipped as a whole is not)
  int flipped = 0;   // Newell normal facing -z
};
Quality quality(const QuadMesh& qm) {
  Quality q;
  for (const auto& f : qm.quads) {
    Eigen::Vector3d P[4];
    for (int i = 0; i < 4; ++i) P[i] = qm.vertices.row(f[i]).transpose();
    const double sj = extract::quad_scaled_jacobian(P[0], P[1], P[2], P[3]);
    q.min_sj = std::min(q.min_sj, sj);
    q.inverted += sj < 0;
    q.flipped += (P[2] - P[0]).cross(P[3] - P[1]).z() < 0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d a = P[(i + 1) % 4] - P[i], b = P[(i + 3) % 4] - P[i];
      const double ang = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
      q.max_deviation = std::max(q.max_deviation, std::abs(ang - 90.0));
    }
  }
  return q;
}

TEST(RelaxCollapsed, FlippedRowIsOpenedAroundItsInvertedEnds) {
  const core::Mesh surface = core::make_grid(16, 16, 1.0, 1.0, 0.0);
  const QuadMesh start = collapsed_row_mesh();
  const Quality q0 = quality(start);
  // Cells 2..4 of row 3 are flipped as a whole (their own normal faces -z, so their scaled
  // Jacobian is small but positive); cells 1 and 5 get a reflex corner (inverted).
  ASSERT_EQ(q0.flipped, 3);
  ASSERT_EQ(q0.inverted, 2);
  ASSERT_LT(q0.min_sj, 0.0);

  // The one-vertex repair, which only sees the scaled Jacobian, mends the two reflex cells but
  // leaves the three flipped ones flipped.
  QuadMesh one = start;
  const auto u = extract::untangle_inverted_quads(one, surface, {}, {});
  EXPECT_EQ(u.inverted_after, 0);
  EXPECT_EQ(quality(one).flipped, 3);

  QuadMesh qm = start;
  const auto r = extract::relax_collapsed_quads(qm, surface, {}, {});
  const Quality q = quality(qm);
  EXPECT_EQ(r.seed_quads, 2);  // the inverted cells; the region around them holds the flipped ones
  EXPECT_EQ(r.inverted_before, 2);
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_EQ(q.flipped, 0);
  EXPECT_NEAR(r.min_scaled_jacobian_after, q.min_sj, 1e-12);
  EXPECT_GT(q.min_sj, 0.5);
  EXPECT_LT(q.max_deviation, 40.0);
  EXPECT_GE(r.rings, 1);
  EXPECT_GT(r.vertices_moved, 4);
  // Stays on the surface (the plane z = 0, inside the square) and moves nothing outside the region:
  // vertices more than max_rings + 1 rings from the collapsed cells keep their positions exactly.
  for (int j = 0; j <= kN; ++j)
    for (int i = 0; i <= kN; ++i) {
      const int v = grid_id(i, j);
      EXPECT_LT(std::abs(qm.vertices(v, 2)), 1e-12);
      EXPECT_GE(qm.vertices(v, 0), -1e-12);
      EXPECT_LE(qm.vertices(v, 0), 1 + 1e-12);
      const int ring = std::max({1 - i, i - 6, 3 - j, j - 4, 0});  // rings from the quads (1..5, 3)
      if (ring > extract::RelaxOptions{}.max_rings + 1) {
        EXPECT_EQ((qm.vertices.row(v) - start.vertices.row(v)).norm(), 0.0) << i << " " << j;
      }
    }
  // The boundary (fixed: no feature edges given) does not move.
  for (int i = 0; i <= kN; ++i)
    for (int v : {grid_id(i, 0), grid_id(i, kN), grid_id(0, i), grid_id(kN, i)})
      EXPECT_EQ((qm.vertices.row(v) - start.vertices.row(v)).norm(), 0.0);
}

TEST(RelaxCollapsed, NothingBelowTheThresholdMovesNothing) {
  const core::Mesh surface = core::make_grid(16, 16, 1.0, 1.0, 0.0);
  QuadMesh qm = collapsed_row_mesh();
  for (int i = 2; i <= 5; ++i) qm.vertices(grid_id(i, 4), 1) = 4.0 / kN;  // the regular grid again
  const QuadMesh start = qm;
  const auto r = extract::relax_collapsed_quads(qm, surface, {}, {});
  EXPECT_EQ(r.seed_quads, 0);
  EXPECT_EQ(r.vertices_moved, 0);
  EXPECT_EQ((qm.vertices - start.vertices).norm(), 0.0);
}

TEST(RelaxCollapsed, M6ConePatchOpensWithoutLeavingSurfaceOrFeatures) {
  const PatchObj sd = read_patch_obj("m6_cone_patch_surface.obj"), qd = read_patch_obj("m6_cone_patch_quads.obj");
  ASSERT_EQ(sd.f.size(), 330u);
  ASSERT_EQ(qd.f.size(), 117u);
  core::Mesh surface;
  surface.vertices.resize(static_cast<int>(sd.v.size()), 3);
  for (size_t i = 0; i < sd.v.size(); ++i) surface.vertices.row(static_cast<int>(i)) = sd.v[i].transpose();
  surface.triangles.resize(static_cast<int>(sd.f.size()), 3);
  for (size_t i = 0; i < sd.f.size(); ++i)
    for (int c = 0; c < 3; ++c) surface.triangles(static_cast<int>(i), c) = sd.f[i][c];
  const core::HalfedgeMesh topo(surface.triangles, surface.num_vertices());
  std::set<std::pair<int, int>> sharp;
  for (const auto& e : sd.l) sharp.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  std::vector<char> feature(topo.num_edges(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    feature[e] = sharp.count({std::min(a, b), std::max(a, b)}) ? 1 : 0;
  }
  QuadMesh start;
  start.vertices.resize(static_cast<int>(qd.v.size()), 3);
  for (size_t i = 0; i < qd.v.size(); ++i) start.vertices.row(static_cast<int>(i)) = qd.v[i].transpose();
  for (const auto& f : qd.f) start.quads.push_back({f[0], f[1], f[2], f[3]});
  start.feature_edges = qd.l;
  start.vertex_source.assign(start.num_vertices(), -1);
  const Quality q0 = quality(start);
  ASSERT_EQ(q0.inverted, 1);
  ASSERT_LT(q0.min_sj, -0.008);
  ASSERT_GT(q0.max_deviation, 89.9);

  QuadMesh one = start;  // the one-vertex repair is stuck here
  EXPECT_EQ(extract::untangle_inverted_quads(one, surface, feature, {}).inverted_after, 1);

  QuadMesh qm = start;
  const auto r = extract::relax_collapsed_quads(qm, surface, feature, {});
  const Quality q = quality(qm);
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_GT(q.min_sj, 0.2);
  EXPECT_LT(q.max_deviation, 80.0);
  EXPECT_GE(r.rings, 1);
  // On the surface; vertices with two feature edges on the sharp edges; the patch border fixed.
  std::map<int, int> feature_degree;
  for (const auto& e : start.feature_edges) ++feature_degree[e[0]], ++feature_degree[e[1]];
  const auto check = extract::check_quad_mesh(start);
  for (int v = 0; v < qm.num_vertices(); ++v) {
    const Eigen::Vector3d p = qm.vertices.row(v).transpose();
    double ds = 1e300, dc = 1e300;
    for (int f = 0; f < surface.num_faces(); ++f)
      ds = std::min(ds, (extract::closest_point_on_triangle(p, surface.vertices.row(surface.triangles(f, 0)).transpose(),
                                                             surface.vertices.row(surface.triangles(f, 1)).transpose(),
                                                             surface.vertices.row(surface.triangles(f, 2)).transpose()) -
                         p)
                            .norm());
    for (const auto& [a, b] : sharp) {
      const Eigen::Vector3d x = surface.vertices.row(a).transpose(), y = surface.vertices.row(b).transpose();
      const double t = std::clamp((p - x).dot(y - x) / (y - x).squaredNorm(), 0.0, 1.0);
      dc = std::min(dc, (x + t * (y - x) - p).norm());
    }
    EXPECT_LT(ds, 1e-9) << "vertex " << v;
    if (feature_degree[v] == 2) {
      EXPECT_LT(dc, 1e-9) << "feature vertex " << v;
    }
    if (check.on_boundary[v]) {
      EXPECT_EQ((qm.vertices.row(v) - start.vertices.row(v)).norm(), 0.0);
    }
  }
}

}  // namespace
}  // namespace rsp::testing
