// Cusp corners (issue 8): a sector between two consecutive constrained edges at a vertex whose angle
// is far below 90 degrees must be mapped to a 0-degree corner of the parameterization when both edges
// stay aligned (the frame is fixed parallel to both). The rsp constraints are then nearly infeasible
// there (measured on S26: sectors of 2.6 / 3.6 / 8.5 degrees, Newton stalls at max|G| 3e-3 on the rows
// next to them). The fix removes the alignment of one of the two edges at the cusp, so the feature
// curve ends next to the other one instead of meeting it tangentially.
#include "stages/features/feature_cusps.h"

#include <cmath>

#include "core/halfedge.h"

namespace rsp::stages {

int drop_cusp_edges(const core::Mesh& mesh, std::vector<char>& constrained, const std::vector<char>& protect,
                    double cusp_angle_deg) {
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
          // Drop the unprotected edge; both unprotected: the shorter one (geometry, not ids).
          int drop = -1;
          if (!protect[e_begin] && !protect[e_end])
            drop = edge_length(e_begin) <= edge_length(e_end) ? e_begin : e_end;
          else if (!protect[e_begin])
            drop = e_begin;
          else if (!protect[e_end])
            drop = e_end;
          if (drop >= 0) {
            constrained[drop] = 0;
            ++dropped_now;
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
