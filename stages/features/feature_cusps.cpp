// Cusp corners (issue 8): a sector between two consecutive constrained edges at a vertex whose angle
// is far below 90 degrees must be mapped to a 0-degree corner of the parameterization when both edges
// stay aligned (the frame is fixed parallel to both). The rsp constraints are then nearly infeasible
// there (measured on S26: sectors of 2.6 / 3.6 / 8.5 degrees, Newton stalls at max|G| 3e-3 on the rows
// next to them). The fix removes the alignment of one of the two edges at the cusp (drop_branch: of the
// whole branch up to its next junction or curve end, so no curve is left dangling), so the feature
// curve ends next to the other one instead of meeting it tangentially.
#include "stages/features/feature_cusps.h"

#include <cmath>

#include "core/halfedge.h"

namespace rsp::stages {

int drop_cusp_edges(const core::Mesh& mesh, std::vector<char>& constrained, const std::vector<char>& protect,
                    double cusp_angle_deg, bool drop_branch) {
  if (!(cusp_angle_deg > 0.0)) return 0;
  const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const int nv = topo.num_vertices();
  auto pos = [&](int v) { return core::Vec3(mesh.vertices.row(v).transpose()); };
  auto corner_angle = [&](int h) {
    const core::Vec3 p = pos(topo.from(h));
    const core::Vec3 a = pos(topo.to(h)) - p, b = pos(topo.opposite_vertex(h)) - p;
    return std::atan2(a.cross(b).norm(), a.dot(b));
  };
  auto edge_length = [&](int e) {
    const int h = topo.edge_h0(e);
    return (pos(topo.to(h)) - pos(topo.from(h))).norm();
  };
  // Constrained edges at a vertex (all incident edges: the ring's outgoing edges, plus the incoming
  // boundary edge of a boundary vertex).
  auto incident = [&](int v) {
    std::vector<int> out;
    const std::vector<int> ring = topo.vertex_corners(v);
    for (int c : ring) out.push_back(topo.edge(c));
    if (topo.is_boundary_vertex(v) && !ring.empty()) out.push_back(topo.edge(core::HalfedgeMesh::prev(ring.back())));
    return out;
  };
  auto other_end = [&](int e, int v) {
    const int h = topo.edge_h0(e);
    return topo.from(h) == v ? topo.to(h) : topo.from(h);
  };
  // The chain of a cusp edge e leaving v (drop_branch): e, then on through vertices with exactly two constrained
  // edges (interior, unprotected), up to the next junction or curve end. Dropping only e would leave a
  // dangling curve end at its far vertex (measured: the worst rsp rows of S5, S24, S25 and
  // cheburashka sat at such ends); with drop_branch the whole chain is dropped, else e alone.
  // Returns its edges and length.
  auto chain = [&](int e, int v, double& length) {
    std::vector<int> edges = {e};
    length = edge_length(e);
    int w = other_end(e, v), cur = e;
    while (drop_branch && w != v && !topo.is_boundary_vertex(w)) {
      int next = -1, count = 0;
      for (int f : incident(w))
        if (constrained[f]) {
          ++count;
          if (f != cur) next = f;
        }
      if (count != 2 || next < 0 || protect[next]) break;
      edges.push_back(next);
      length += edge_length(next);
      cur = next;
      w = other_end(next, w);
    }
    return edges;
  };
  const double limit = cusp_angle_deg * M_PI / 180.0;
  int dropped = 0;
  for (int pass = 0; pass < 4; ++pass) {
    int dropped_now = 0;
    for (int v = 0; v < nv; ++v) {
      const std::vector<int> ring = topo.vertex_corners(v);
      const int n = static_cast<int>(ring.size());
      if (n == 0) continue;
      // Sector boundaries: the outgoing edge of a corner whose previous corner's incoming edge is
      // constrained (ring corners are ccw; the boundary walk starts after the boundary edge).
      int start = -1;
      for (int j = 0; j < n && start < 0; ++j)
        if (constrained[topo.edge(ring[j])]) start = j;
      if (start < 0) continue;
      if (topo.is_boundary_vertex(v)) start = 0;
      double angle = 0.0;
      int first = ring[start];
      for (int jj = 0; jj < n; ++jj) {
        const int c = ring[(start + jj) % n];
        angle += corner_angle(c);
        const int e_end = topo.edge(core::HalfedgeMesh::prev(c));
        if (!constrained[e_end] && jj != n - 1) continue;
        const int e_begin = topo.edge(first);
        if (constrained[e_end] && e_end != e_begin && angle < limit) {
          // Drop the unprotected chain; both unprotected: the shorter one (geometry, not ids).
          std::vector<int> drop;
          double lb = 0, le = 0;
          const std::vector<int> cb = protect[e_begin] ? std::vector<int>{} : chain(e_begin, v, lb);
          const std::vector<int> ce = protect[e_end] ? std::vector<int>{} : chain(e_end, v, le);
          if (!cb.empty() && !ce.empty())
            drop = (lb < le || (lb == le && edge_length(e_begin) <= edge_length(e_end))) ? cb : ce;
          else
            drop = cb.empty() ? ce : cb;
          if (!drop.empty()) {
            for (int d : drop) constrained[d] = 0;
            dropped_now += static_cast<int>(drop.size());
            break;  // the ring changed: re-walk this vertex in the next pass
          }
        }
        angle = 0.0;
        if (jj + 1 < n) first = ring[(start + jj + 1) % n];
      }
    }
    dropped += dropped_now;
    if (dropped_now == 0) break;
  }
  return dropped;
}

}  // namespace rsp::stages
