// Cones of index +3/4 (valence 1), the decimated-knight failure at 4000 quads ("grid vertices
// [1753 3835 3971 3835]: repeats a vertex"): the only grid cell at such a cone is folded onto itself
// and no pure quad mesh can keep it (extract/cone_cells.h). Synthetic case: the "envelope" sphere,
// the square [0,k]^2 with its bottom glued to its left side ((t,0) ~ (0,t)) and its right side to
// its top ((k,t) ~ (t,k)). Cones: (0,0) and (k,k) of index 3/4 (uv angle pi/2), (k,0) ~ (0,k) of
// index 2/4; k^2 cells, two of them folded.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "core/error.h"
#include "core/halfedge.h"
#include "extract/cone_cells.h"
#include "extract/extract_quads.h"
#include "tests/extract/extract_test_util.h"
#include "tests/support/igm_generators.h"

namespace rsp::testing {
namespace {

using extract::check_quad_mesh;
using extract::extract_quad_mesh;
using extract::ExtractOptions;

struct Envelope {
  quantize::IntegerGridMap igm;
  int cone_a = -1, cone_b = -1, cone_half = -1;  // mesh vertices at uv (0,0), (k,k), (k,0)
};

// n x n mesh cells, uv [0,k]^2. Each cell: its 4 corners and two inner points (2/3, 1/3), (1/3, 2/3)
// (of the cell), 6 triangles (the triangles on the 4 sides: corner s, corner s+1, inner point), so
// that the corner cells give the cones a ring of 3 vertices.
// 3D: the folded point (max(u,v), min(u,v)) with height +-(u-v) u v (k-u) (k-v) / k^3 (the two
// triangles u > v and u < v form a lens; glued points get the same position).
Envelope make_envelope(int n, int k) {
  Envelope env;
  const double h = static_cast<double>(k) / n;
  auto canon = [&](int i, int j) {
    if (j == 0 && i > 0) j = i, i = 0;
    if (i == n && j < n) i = j, j = n;
    return std::make_pair(i, j);
  };
  std::map<std::pair<int, int>, int> id;
  std::vector<Eigen::Vector2d> vuv;  // uv of a representative, for the 3D position
  auto vertex = [&](int i, int j) {
    const auto c = canon(i, j);
    auto it = id.find(c);
    if (it != id.end()) return it->second;
    const int v = static_cast<int>(vuv.size());
    id[c] = v;
    vuv.push_back(h * Eigen::Vector2d(i, j));
    return v;
  };
  // Edges split at their midpoint (side 0 bottom, 1 right, 2 top, 3 left of cell (i, j)): the two far
  // edges of each folded corner cell would join the same two vertices (a double edge).
  std::set<std::array<int, 3>> split = {{0, 0, 1}, {0, 0, 2}, {1, 0, 3}, {0, 1, 0},
                                        {n - 1, n - 1, 0}, {n - 1, n - 1, 3}, {n - 1, n - 2, 2}, {n - 2, n - 1, 1}};
  std::map<std::array<int, 4>, int> midpoint;  // lattice end points (sorted) -> vertex
  std::vector<std::array<int, 3>> tris;
  std::vector<std::array<Eigen::Vector2d, 3>> tuv;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::array<std::array<int, 2>, 4> L = {{{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
      std::vector<std::pair<int, Eigen::Vector2d>> P;  // 0..3 corners, 4 = m1, 5 = m2
      for (const auto& l : L) P.push_back({vertex(l[0], l[1]), h * Eigen::Vector2d(l[0], l[1])});
      for (const Eigen::Vector2d& off : {Eigen::Vector2d(2.0 / 3, 1.0 / 3), Eigen::Vector2d(1.0 / 3, 2.0 / 3)}) {
        P.push_back({static_cast<int>(vuv.size()), h * (Eigen::Vector2d(i, j) + off)});
        vuv.push_back(P.back().second);
      }
      // Triangle containing side s (as its edge from corner s to corner s+1), with its third point.
      const int side_third[4] = {4, 4, 5, 5};
      std::vector<std::array<int, 3>> T = {{0, 4, 5}, {4, 2, 5}};
      for (int sd = 0; sd < 4; ++sd) {
        const int a = sd, b = (sd + 1) % 4, t = side_third[sd];
        if (!split.count({i, j, sd})) {
          T.push_back({a, b, t});
          continue;
        }
        std::array<int, 4> key = {L[a][0], L[a][1], L[b][0], L[b][1]};
        if (std::make_pair(key[0], key[1]) > std::make_pair(key[2], key[3])) key = {key[2], key[3], key[0], key[1]};
        const Eigen::Vector2d uvm = 0.5 * (P[a].second + P[b].second);
        auto it = midpoint.find(key);
        if (it == midpoint.end()) {
          it = midpoint.emplace(key, static_cast<int>(vuv.size())).first;
          vuv.push_back(uvm);
        }
        P.push_back({it->second, uvm});
        const int e = static_cast<int>(P.size()) - 1;
        T.push_back({a, e, t});
        T.push_back({e, b, t});
      }
      for (const auto& t : T) {
        tris.push_back({P[t[0]].first, P[t[1]].first, P[t[2]].first});
        tuv.push_back({P[t[0]].second, P[t[1]].second, P[t[2]].second});
      }
    }
  auto& m = env.igm.mesh;
  m.vertices.resize(static_cast<int>(vuv.size()), 3);
  for (int v = 0; v < static_cast<int>(vuv.size()); ++v) {
    const double u = vuv[v].x(), w = vuv[v].y();
    m.vertices.row(v) << std::max(u, w), std::min(u, w), (u - w) * u * w * (k - u) * (k - w) / (k * k * k);
  }
  m.triangles.resize(static_cast<int>(tris.size()), 3);
  env.igm.corner_uv.resize(3 * tris.size());
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) {
      m.triangles(f, c) = tris[f][c];
      env.igm.corner_uv[3 * f + c] = tuv[f][c];
    }
  const core::HalfedgeMesh topo(m.triangles, m.num_vertices());
  env.igm.edge_feature.assign(topo.num_edges(), 0);
  env.igm.vertex_index_quarters.assign(m.num_vertices(), 0);
  env.cone_a = id.at(canon(0, 0));
  env.cone_b = id.at(canon(n, n));
  env.cone_half = id.at(canon(n, 0));
  env.igm.vertex_index_quarters[env.cone_a] = 3;
  env.igm.vertex_index_quarters[env.cone_b] = 3;
  env.igm.vertex_index_quarters[env.cone_half] = 2;
  compute_transitions_from_uv(env.igm);
  return env;
}

TEST(ExtractValence1Cone, EnvelopeIsAClosedSphereWithTheExpectedCones) {
  const Envelope env = make_envelope(8, 4);
  const core::HalfedgeMesh topo(env.igm.mesh.triangles, env.igm.mesh.num_vertices());
  EXPECT_EQ(topo.euler_characteristic(), 2);
  EXPECT_EQ(topo.num_boundary_loops(), 0);
  int rotated = 0;
  for (const auto& t : env.igm.edge_transition) rotated += t.rotation != 0;
  EXPECT_EQ(rotated, 2 * 8);  // the two glued sides, 8 mesh edges each
}

TEST(ExtractValence1Cone, FoldedCellsAreDissolvedIntoAValidQuadMesh) {
  for (const auto& [n, k] : std::vector<std::pair<int, int>>{{8, 4}, {12, 6}}) {
    const Envelope env = make_envelope(n, k);
    ExtractOptions o;
    o.fix_inverted_quads = false;  // the topology and the grid positions are under test
    const auto r = extract_quad_mesh(env.igm, o);
    SCOPED_TRACE("n " + std::to_string(n) + " k " + std::to_string(k));
    EXPECT_NEAR(r.report.uv_area, k * k, 1e-9);
    EXPECT_EQ(r.report.num_cone_cells_dissolved, 2);
    EXPECT_EQ(r.report.num_faces_rejected, 0);
    EXPECT_EQ(r.mesh.num_quads(), k * k - 2);
    const auto c = check_quad_mesh(r.mesh);
    EXPECT_TRUE(c.is_valid_quad_mesh()) << c.summary();
    EXPECT_EQ(c.num_isolated_vertices, 0);
    EXPECT_EQ(c.euler_characteristic, 2);
    EXPECT_EQ(c.num_boundary_loops, 0);
    // Grid points: (k+1)^2 - (2k - 1) glued, less the two cones. Valences: the index-2/4 cone and
    // the two corners that took the 3/4 cones' places have 2, the opposite corners 3, the rest 4.
    EXPECT_EQ(r.mesh.num_vertices(), (k + 1) * (k + 1) - (2 * k - 1) - 2);
    EXPECT_EQ(valence_histogram(c, false), (std::map<int, int>{{2, 3}, {3, 2}, {4, r.mesh.num_vertices() - 5}}));
    // The valence-2 corners sit on the cones (position and source vertex).
    for (int cone : {env.cone_a, env.cone_b}) {
      int found = -1;
      for (int v = 0; v < r.mesh.num_vertices(); ++v)
        if (r.mesh.vertex_source[v] == cone) found = v;
      ASSERT_GE(found, 0) << "no quad vertex on cone " << cone;
      EXPECT_EQ(c.valence[found], 2);
      EXPECT_EQ((r.mesh.vertices.row(found) - env.igm.mesh.vertices.row(cone)).norm(), 0.0);
    }
  }
}

TEST(ExtractValence1Cone, WithoutDissolvingTheStageFailsNamingTheCone) {
  const Envelope env = make_envelope(8, 4);
  ExtractOptions o;
  o.dissolve_folded_cone_cells = false;
  try {
    extract_quad_mesh(env.igm, o);
    FAIL() << "expected a failure";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("2 faces rejected"), std::string::npos) << msg;
    EXPECT_NE(msg.find("folded cell at the valence-1 cone (index 3/4) on mesh vertex"), std::string::npos) << msg;
  }
}

TEST(ExtractValence1Cone, FoldedCellPatternOnlyWithAValence1Apex) {
  auto cone7 = [](int g) { return g == 7; };
  EXPECT_EQ(extract::folded_cone_cell_apex({1, 2, 7, 2}, cone7), 2);
  EXPECT_EQ(extract::folded_cone_cell_apex({7, 2, 1, 2}, cone7), 0);
  EXPECT_EQ(extract::folded_cone_cell_apex({2, 7, 2, 1}, cone7), 1);
  EXPECT_EQ(extract::folded_cone_cell_apex({1, 2, 3, 2}, cone7), -1);  // no cone
  EXPECT_EQ(extract::folded_cone_cell_apex({1, 7, 1, 7}, cone7), -1);  // two repeats
  EXPECT_EQ(extract::folded_cone_cell_apex({1, 2, 7, 3}, cone7), -1);  // no repeat
  // A cone that also lies on an accepted face cannot be dropped.
  const auto rep = extract::dissolve_folded_cone_cells({{7, 4, 5, 6}}, {{1, 2, 7, 2}}, cone7, [](int) { return true; });
  EXPECT_EQ(rep.cells_dissolved, 0);
  ASSERT_EQ(rep.problems.size(), 1u);
  EXPECT_NE(rep.problems[0].find("lies on other faces"), std::string::npos);
  const auto ok = extract::dissolve_folded_cone_cells({{2, 4, 5, 1}}, {{1, 2, 7, 2}}, cone7, [](int) { return true; });
  EXPECT_EQ(ok.cells_dissolved, 1);
  EXPECT_EQ(ok.removed_vertices, std::vector<int>{7});
  ASSERT_EQ(ok.moved_to_cone.size(), 1u);
  EXPECT_EQ(ok.moved_to_cone[0], std::make_pair(2, 7));
}

}  // namespace
}  // namespace rsp::testing
