// Parity conflicts of greedy rounding (QUANTIZE_EXTRACT.md 2.5, 6.3): a cone is the fixed point
// c = (I-R)^-1 t of its transitions (c = t/2 for a half turn), so rounding in the wrong order can
// force a cone or feature iso-value onto a half integer. parity_repair_max_class re-rounds.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/halfedge.h"
#include "quantize/quantize.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

// Pillowcase: two n x n grids on [0,a] x [0,b] (top z >= 0, bottom z <= 0) glued along their
// boundary. Top uv = s (x, y), bottom uv = s (x, -y): half-turn transitions across x = 0 and x = a,
// translations across y = 0 / y = b; four cones of angle pi (index quarters 2) at the corners.
SeamlessMap make_pillowcase(int n, double a, double b, double s, int feature_row = -1) {
  auto top_id = [&](int i, int j) { return j * (n + 1) + i; };
  const int nt = (n + 1) * (n + 1);
  std::vector<int> bot(nt, -1);
  int nv = nt;
  for (int j = 1; j < n; ++j)
    for (int i = 1; i < n; ++i) bot[top_id(i, j)] = nv++;
  auto bot_id = [&](int i, int j) { const int t = top_id(i, j); return bot[t] < 0 ? t : bot[t]; };
  SeamlessMap m;
  m.mesh.vertices.resize(nv, 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = a * i / n, y = b * j / n;
      const double z = 0.3 * std::sin(M_PI * i / n) * std::sin(M_PI * j / n);
      m.mesh.vertices.row(top_id(i, j)) << x, y, z;
      if (bot[top_id(i, j)] >= 0) m.mesh.vertices.row(bot[top_id(i, j)]) << x, y, -z;
    }
  std::vector<std::array<int, 3>> tris;
  std::vector<Eigen::Vector2d> uv;
  auto pos = [&](int i, int j, bool top) { return Eigen::Vector2d(s * a * i / n, (top ? 1 : -1) * s * b * j / n); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int q[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
      // diagonal never between two boundary vertices (they are shared by both sheets)
      const bool other = (i == n - 1 && j == 0) || (i == 0 && j == n - 1);
      const int tri_a[2][3] = {{0, 1, 2}, {0, 2, 3}}, tri_b[2][3] = {{0, 1, 3}, {1, 2, 3}};
      for (const auto& t : other ? tri_b : tri_a) {
        tris.push_back({top_id(q[t[0]][0], q[t[0]][1]), top_id(q[t[1]][0], q[t[1]][1]), top_id(q[t[2]][0], q[t[2]][1])});
        for (int c = 0; c < 3; ++c) uv.push_back(pos(q[t[c]][0], q[t[c]][1], true));
        // bottom: reversed orientation in 3D (outward normal -z), mirrored uv keeps it positive
        const int r[3] = {t[0], t[2], t[1]};
        tris.push_back({bot_id(q[r[0]][0], q[r[0]][1]), bot_id(q[r[1]][0], q[r[1]][1]), bot_id(q[r[2]][0], q[r[2]][1])});
        for (int c = 0; c < 3; ++c) uv.push_back(pos(q[r[c]][0], q[r[c]][1], false));
      }
    }
  m.mesh.triangles.resize(static_cast<int>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f) m.mesh.triangles.row(static_cast<int>(f)) << tris[f][0], tris[f][1], tris[f][2];
  m.corner_uv = uv;
  m.edge_rotation = testing::infer_edge_rotations(m.mesh, m.corner_uv);
  m.edge_feature.assign(m.edge_rotation.size(), 0);
  if (feature_row >= 0) {  // top-sheet grid line y = feature_row b / n (0: the glued side y = 0)
    const core::HalfedgeMesh topo(m.mesh.triangles, nv);
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int u = topo.from(topo.edge_h0(e)), w = topo.to(topo.edge_h0(e));
      if (u < nt && w < nt && u / (n + 1) == feature_row && w / (n + 1) == feature_row) m.edge_feature[e] = 1;
    }
  }
  m.vertex_index_quarters.assign(nv, 0);
  for (const int v : {top_id(0, 0), top_id(n, 0), top_id(n, n), top_id(0, n)}) m.vertex_index_quarters[v] = 2;
  return m;
}

std::string outcome(const SeamlessMap& m, int repair, bool cut_nodes, QuantizeResult* res = nullptr) {
  QuantizeOptions o;
  o.uv_scale = 1.0;
  o.max_scale_steps = 0;
  o.parity_repair_max_class = repair;
  o.round_cut_nodes = cut_nodes;
  try {
    QuantizeResult r = quantize_seamless_map(m, o);
    const std::string s = r.validity.valid ? "valid" : "invalid";
    if (res) *res = std::move(r);
    return s;
  } catch (const core::Error& e) {
    return e.what();
  }
}

// Half-turn cones (c = t/2): with the repair on, every scale gives a valid map whose four cones are
// on integer points, and the repair changes nothing where no conflict arises (same quad count).
TEST(QuantizeParity, PillowcaseHalfTurnConesStayIntegral) {
  for (int fr = 0; fr < 3; fr += 2)
    for (int i = 0; i < 4; ++i) {
      const double s = 2.1 + 0.74 * i;
      const SeamlessMap m = make_pillowcase(6, 1.0, 0.77, s, fr);
      QuantizeResult on, off;
      ASSERT_EQ(outcome(m, 2, false, &on), "valid") << "scale " << s;
      ASSERT_EQ(outcome(m, -1, false, &off), "valid") << "scale " << s;
      EXPECT_EQ(on.report.num_cones, 4);
      EXPECT_EQ(on.validity.num_non_integer_cones, 0);
      EXPECT_EQ(on.validity.num_bad_angle_sums, 0);
      EXPECT_EQ(on.report.expected_quads, off.report.expected_quads) << "scale " << s;
      EXPECT_GT(on.report.expected_quads, 0);
    }
}

}  // namespace
}  // namespace rsp::quantize
