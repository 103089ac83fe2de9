// Cusp corners (issue 8): a sector between two consecutive constrained edges at a vertex whose angle
// is far below 90 degrees must be mapped to a 0-degree corner of the parameterization when both edges
// stay aligned (the frame is fixed parallel to both). The rsp constraints are then nearly infeasible
// there (measured on S26: sectors of 2.6 / 3.6 / 8.5 degrees, Newton stalls at max|G| 3e-3 on the rows
// next to them). The fix removes the alignment of one of the two edges at the cusp (drop_branch: of the
// whole branch up to its next junction or curve end, so no curve is left dangling), so the feature
// curve ends next to the other one instead of meeting it tangentially. Default (trim_width = 1): the
// dropped curve of a hairpin cusp is trimmed until its end faces a sliver at least one mean edge length
// wide (S5: 50 of 1086 sharp edges unflagged instead of 224 with drop_branch; rsp converges in 9 its
// instead of failing). Junction cusps are trimmed the same way where the trim reaches that width before
// the curve stops (S9: its junction cusps v12/v13/v32/v45 are fillets whose ends faced 0.13-0.18 edge
// lengths; trimmed, rsp converges in 7-8 its instead of failing; S26's short junction curves
// cannot reach the width and keep the one-edge drop).
#include "stages/features/feature_cusps.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/halfedge.h"

namespace rsp::stages {

int drop_cusp_edges(const core::Mesh& mesh, std::vector<char>& constrained, const std::vector<char>& protect,
                    double cusp_angle_deg, bool drop_branch, double trim_width, bool trim_junctions) {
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
  // Mean length of the constrained edges (the unit of trim_width).
  double mean_length = 0.0;
  {
    int count = 0;
    for (int e = 0; e < topo.num_edges(); ++e)
      if (constrained[e]) mean_length += edge_length(e), ++count;
    if (count > 0) mean_length /= count;
  }
  // Next edge of a curve at w after edge cur: the other constrained edge of a vertex with exactly two
  // (interior), else -1 (junction, curve end, boundary).
  auto continue_curve = [&](int w, int cur) {
    if (topo.is_boundary_vertex(w)) return -1;
    int next = -1, count = 0;
    for (int f : incident(w))
      if (constrained[f]) {
        ++count;
        if (f != cur) next = f;
      }
    return count == 2 ? next : -1;
  };
  // Vertices of the curve leaving v along e, up to 64 edges (for the trim distance).
  auto leg = [&](int e, int v) {
    std::vector<int> verts = {v};
    int w = other_end(e, v), cur = e;
    verts.push_back(w);
    for (int k = 0; k < 64 && w != v; ++k) {
      const int next = continue_curve(w, cur);
      if (next < 0) break;
      cur = next;
      w = other_end(next, w);
      verts.push_back(w);
    }
    return verts;
  };
  auto distance_to_polyline = [&](const core::Vec3& p, const std::vector<int>& verts) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k + 1 < verts.size(); ++k) {
      const core::Vec3 a = pos(verts[k]), d = pos(verts[k + 1]) - a;
      const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      best = std::min(best, (p - (a + t * d)).norm());
    }
    return best;
  };
  // The chain of a cusp edge e leaving v: e, then on through vertices with exactly two constrained
  // edges (interior, unprotected). drop_branch: up to the next junction or curve end. Else, with
  // trim_width > 0 at a hairpin (v has exactly these two constrained edges), or at a junction with
  // trim_junctions if the chain reaches the width (else e alone: S26): while the chain's far vertex
  // lies closer than trim_width mean
  // constrained-edge lengths to the kept curve (the other edge's leg), so the curve end left behind sits where the sliver
  // between the two curves is at least that wide (issue 8: the worst rsp rows of S5, S24, S25 sat at the
  // curve ends one edge from the cusp, where the sliver is a fraction of an edge wide while both curves
  // stay aligned; a whole branch is not needed). Else e alone. Returns its edges and length.
  auto chain = [&](int e, int v, int kept, double& length) {
    std::vector<int> edges = {e};
    length = edge_length(e);
    int at_v = 0;  // constrained edges at the cusp vertex: 2 = a hairpin (the curve folds back on itself)
    for (int f : incident(v)) at_v += constrained[f] != 0;
    const bool junction = at_v > 2;
    const bool trim = !drop_branch && trim_width > 0.0 && (at_v == 2 || (junction && trim_junctions));
    const std::vector<int> kept_leg = trim ? leg(kept, v) : std::vector<int>{};
    int w = other_end(e, v), cur = e;
    bool reached = false;  // the chain's far vertex is at least trim_width from the kept curve
    while (w != v) {
      if (!drop_branch && (kept_leg.empty() || distance_to_polyline(pos(w), kept_leg) >= trim_width * mean_length)) {
        reached = true;
        break;
      }
      const int next = continue_curve(w, cur);
      if (next < 0 || protect[next]) break;
      edges.push_back(next);
      length += edge_length(next);
      cur = next;
      w = other_end(next, w);
    }
    // At a junction, a trim that stops at another junction or curve end before the gap is wide enough
    // leaves the end where it was (the short curves of S26's junction cusps): the cusp edge alone.
    if (trim && junction && !reached) {
      edges.resize(1);
      length = edge_length(e);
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
          const std::vector<int> cb = protect[e_begin] ? std::vector<int>{} : chain(e_begin, v, e_end, lb);
          const std::vector<int> ce = protect[e_end] ? std::vector<int>{} : chain(e_end, v, e_begin, le);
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
