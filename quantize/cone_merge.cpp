#include "quantize/cone_merge.h"

#include <algorithm>
#include <map>
#include <set>

#include "core/halfedge.h"
#include "quantize/grid_math.h"

namespace rsp::quantize {

using core::HalfedgeMesh;
using Eigen::Vector2d;

ConeMergeReport merge_coincident_cones(IntegerGridMap& igm) {
  ConeMergeReport rep;
  while (true) {
    const HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
    const int ne = topo.num_edges(), nv = topo.num_vertices();
    std::vector<char> feature_vertex(nv, 0);
    for (int e = 0; e < ne; ++e)
      if (igm.edge_feature[e] || topo.is_boundary_edge(e))
        feature_vertex[topo.from(topo.edge_h0(e))] = feature_vertex[topo.to(topo.edge_h0(e))] = 1;
    int pick = -1;
    for (int e = 0; e < ne && pick < 0; ++e) {
      if (topo.is_boundary_edge(e)) continue;
      const int h = topo.edge_h0(e), a = topo.from(h), b = topo.to(h);
      const int qa = igm.vertex_index_quarters[a], qb = igm.vertex_index_quarters[b];
      if (qa == 0 || qb == 0) continue;
      if (igm.corner_uv[h] != igm.corner_uv[HalfedgeMesh::next(h)]) continue;
      // eligible: merged index in -1..1, no feature/boundary at either end, link condition
      bool ok = std::abs(qa + qb) <= 1 && !feature_vertex[a] && !feature_vertex[b];
      if (ok) {
        std::set<int> na, nb;
        for (const int c : topo.vertex_corners(a)) na.insert(topo.to(c));
        for (const int c : topo.vertex_corners(b)) nb.insert(topo.to(c));
        int common = 0;
        for (const int w : na) common += nb.count(w) != 0;
        ok = common == 2;
      }
      if (!ok) {
        ++rep.num_skipped;
        continue;
      }
      pick = e;
    }
    if (pick < 0) break;
    // Collapse b onto a: drop the two faces of the edge; b's corners become a's (same uv).
    const int h0 = topo.edge_h0(pick), h1 = topo.edge_h1(pick);
    const int a = topo.from(h0), b = topo.to(h0);
    const int f0 = HalfedgeMesh::face(h0), f1 = HalfedgeMesh::face(h1);
    const int nf = topo.num_faces();
    // Per-edge data of the new mesh: features by vertex pair (after the merge); transitions from
    // the uv of the shared edge's endpoints (exact for an IGM: non-zero edges fix the rotation).
    std::vector<int> new_of_old(nf, -1);
    int k = 0;
    for (int f = 0; f < nf; ++f)
      if (f != f0 && f != f1) new_of_old[f] = k++;
    core::Mesh m = igm.mesh;
    m.triangles.resize(k, 3);
    std::vector<Vector2d> uv(3 * k);
    for (int f = 0; f < nf; ++f) {
      if (new_of_old[f] < 0) continue;
      for (int c = 0; c < 3; ++c) {
        const int v = igm.mesh.triangles(f, c);
        m.triangles(new_of_old[f], c) = v == b ? a : v;
        uv[3 * new_of_old[f] + c] = igm.corner_uv[3 * f + c];
      }
    }
    std::map<std::pair<int, int>, char> feature_of_pair;
    for (int e = 0; e < ne; ++e) {
      int p = topo.from(topo.edge_h0(e)), q = topo.to(topo.edge_h0(e));
      if (p == b) p = a;
      if (q == b) q = a;
      auto& slot = feature_of_pair[{std::min(p, q), std::max(p, q)}];
      slot |= igm.edge_feature[e];
    }
    const HalfedgeMesh nt(m.triangles, m.num_vertices());
    IntegerGridMap out;
    out.mesh = m;
    out.corner_uv = uv;
    out.vertex_index_quarters = igm.vertex_index_quarters;
    out.vertex_index_quarters[a] += out.vertex_index_quarters[b];
    out.vertex_index_quarters[b] = 0;
    out.edge_transition.assign(nt.num_edges(), GridTransition{});
    out.edge_feature.assign(nt.num_edges(), 0);
    for (int e = 0; e < nt.num_edges(); ++e) {
      const int g0 = nt.edge_h0(e), g1 = nt.edge_h1(e);
      const int p = nt.from(g0), q = nt.to(g0);
      out.edge_feature[e] = feature_of_pair[{std::min(p, q), std::max(p, q)}];
      if (g1 < 0) continue;
      // transition chart(face(g0)) -> chart(face(g1)) from the shared edge's two endpoints
      const Vector2d s0 = uv[g0], s1 = uv[HalfedgeMesh::next(g0)];
      const Vector2d t1 = uv[g1], t0 = uv[HalfedgeMesh::next(g1)];  // g1 runs q -> p
      const int r = best_rotation(s1 - s0, t1 - t0);
      const Vector2d tr = t0 - rotate_quarters(r, s0);
      out.edge_transition[e] = {r, std::llround(tr.x()), std::llround(tr.y())};
    }
    igm = std::move(out);
    ++rep.num_merged;
  }
  return rep;
}

}  // namespace rsp::quantize
