#include "quantize/disk_charts.h"

#include <cmath>
#include <numeric>
#include <queue>
#include <string>

#include "core/error.h"
#include "quantize/grid_math.h"

namespace rsp::quantize {

using core::HalfedgeMesh;
using Eigen::Vector2d;

namespace {

struct Rigid {  // p -> i^r p + t
  int r = 0;
  Vector2d t = Vector2d::Zero();
  Vector2d apply(const Vector2d& p) const { return rotate_quarters(r, p) + t; }
  Rigid inverse() const { return {mod4(-r), -rotate_quarters(-r, t)}; }
  Rigid then(const Rigid& outer) const { return {mod4(outer.r + r), rotate_quarters(outer.r, t) + outer.t}; }
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

Vector2d edge_translation(const HalfedgeMesh& topo, const std::vector<Vector2d>& uv, int e, int rotation,
                          Vector2d* at_second) {
  const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
  const Vector2d ta = uv[HalfedgeMesh::next(h1)] - rotate_quarters(rotation, uv[h0]);
  if (at_second) *at_second = uv[h1] - rotate_quarters(rotation, uv[HalfedgeMesh::next(h0)]);
  return ta;
}

DiskCharts build_disk_charts(const SeamlessMap& map, const HalfedgeMesh& topo) {
  const int nf = topo.num_faces(), ne = topo.num_edges();
  if (static_cast<int>(map.corner_uv.size()) != 3 * nf || static_cast<int>(map.edge_rotation.size()) != ne ||
      static_cast<int>(map.edge_feature.size()) != ne ||
      static_cast<int>(map.vertex_index_quarters.size()) != topo.num_vertices())
    throw core::Error(core::ErrorCode::bad_input_data,
                      "seamless map arrays do not match the mesh (corner_uv 3#F, edge arrays #E, vertex #V)");
  for (const auto& p : map.corner_uv)
    if (!p.allFinite()) throw core::Error(core::ErrorCode::bad_input_data, "seamless map has non-finite uv");

  DiskCharts d;
  // Input transitions and seam residual.
  std::vector<Rigid> tr(ne);
  for (int e = 0; e < ne; ++e) {
    if (topo.is_boundary_edge(e)) continue;
    Vector2d tb;
    const Vector2d ta = edge_translation(topo, map.corner_uv, e, map.edge_rotation[e], &tb);
    d.max_seam_residual = std::max(d.max_seam_residual, (ta - tb).norm());
    tr[e] = {mod4(map.edge_rotation[e]), 0.5 * (ta + tb)};
  }
  // BFS over faces: chart g_f of every face so that tree transitions become the identity.
  std::vector<Rigid> g(nf);
  std::vector<char> seen(nf, 0), tree(ne, 0);
  for (int root = 0; root < nf; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    std::queue<int> q;
    q.push(root);
    while (!q.empty()) {
      const int f = q.front();
      q.pop();
      for (int c = 0; c < 3; ++c) {
        const int h = 3 * f + c, ht = topo.twin(h);
        if (ht < 0) continue;
        const int gf = HalfedgeMesh::face(ht), e = topo.edge(h);
        if (seen[gf]) continue;
        seen[gf] = 1;
        tree[e] = 1;
        const Rigid t_fg = topo.edge_h0(e) == h ? tr[e] : tr[e].inverse();  // chart f -> chart gf
        g[gf] = t_fg.inverse().then(g[f]);                                   // g_gf = g_f o t_fg^-1
        q.push(gf);
      }
    }
  }
  d.corner_uv.resize(3 * nf);
  for (int h = 0; h < 3 * nf; ++h) {
    d.corner_uv[h] = g[HalfedgeMesh::face(h)].apply(map.corner_uv[h]);
    d.uv_extent = std::max(d.uv_extent, d.corner_uv[h].cwiseAbs().maxCoeff());
  }
  d.edge_rotation.assign(ne, 0);
  d.edge_cut.assign(ne, 0);
  const double tol = std::max(1e-9 * std::max(1.0, d.uv_extent), 10.0 * d.max_seam_residual);
  std::vector<int> parent(3 * nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (int e = 0; e < ne; ++e) {
    if (topo.is_boundary_edge(e)) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const int r = mod4(g[HalfedgeMesh::face(h1)].r + map.edge_rotation[e] - g[HalfedgeMesh::face(h0)].r);
    d.edge_rotation[e] = r;
    Vector2d tb;
    const Vector2d ta = edge_translation(topo, d.corner_uv, e, r, &tb);
    const bool identity = tree[e] || (r == 0 && ta.norm() <= tol && tb.norm() <= tol);
    if (!identity) {
      d.edge_cut[e] = 1;
      ++d.num_cut_edges;
      continue;
    }
    if (r != 0)
      throw core::Error(core::ErrorCode::internal, "tree edge " + std::to_string(e) + " kept a rotation");
    auto unite = [&](int a, int b) { parent[find_root(parent, a)] = find_root(parent, b); };
    unite(h0, HalfedgeMesh::next(h1));
    unite(HalfedgeMesh::next(h0), h1);
  }
  d.corner_disk_vertex.assign(3 * nf, -1);
  std::vector<int> id_of_root(3 * nf, -1);
  for (int h = 0; h < 3 * nf; ++h) {
    const int root = find_root(parent, h);
    if (id_of_root[root] < 0) id_of_root[root] = d.num_disk_vertices++;
    d.corner_disk_vertex[h] = id_of_root[root];
  }
  return d;
}

}  // namespace rsp::quantize
