#include "quantize/feature_sectors.h"

#include <cmath>
#include <sstream>

#include "core/halfedge.h"
#include "quantize/grid_math.h"

namespace rsp::quantize {

using core::HalfedgeMesh;
using Eigen::Vector2d;

namespace {

// 0 if the uv segment is (closer to) a u = const line, 1 for v = const.
int axis_of(const Vector2d& d) { return std::abs(d.x()) <= std::abs(d.y()) ? 0 : 1; }

double corner_angle(const std::vector<Vector2d>& uv, int h) {
  const int f = HalfedgeMesh::face(h), c = HalfedgeMesh::corner(h);
  const Vector2d e1 = uv[3 * f + (c + 1) % 3] - uv[h], e2 = uv[3 * f + (c + 2) % 3] - uv[h];
  return std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
}

}  // namespace

FeatureSectorReport analyze_feature_sectors(const SeamlessMap& map) {
  FeatureSectorReport rep;
  const HalfedgeMesh topo(map.mesh.triangles, map.mesh.num_vertices());
  const auto& uv = map.corner_uv;
  auto is_feature = [&](int e) { return topo.is_boundary_edge(e) || map.edge_feature[e] != 0; };
  for (int v = 0; v < topo.num_vertices(); ++v) {
    const std::vector<int> ring = topo.vertex_corners(v);
    if (ring.empty()) continue;
    const int n = static_cast<int>(ring.size());
    // Corner h at v spans from its outgoing edge edge(h) (v -> to(h)) ccw to edge(prev(h)).
    std::vector<int> starts;
    for (int i = 0; i < n; ++i)
      if (is_feature(topo.edge(ring[i]))) starts.push_back(i);
    const bool on_boundary = topo.is_boundary_vertex(v);
    // interior: sectors between consecutive feature edges (cyclic); boundary: the ring starts at a
    // boundary edge and ends at the other one, so every start opens a sector up to the next or n.
    if (on_boundary ? starts.empty() : starts.size() < 2) continue;
    ++rep.num_feature_vertices;
    FeatureVertex fv;
    fv.vertex = v;
    fv.total_quarters = (on_boundary ? 2 : 4) - map.vertex_index_quarters[v];
    int min_sum = 0, parity = 0;
    for (size_t s = 0; s < starts.size(); ++s) {
      FeatureSector sec;
      sec.first_corner = ring[starts[s]];
      const int end = s + 1 < starts.size() ? starts[s + 1] : (on_boundary ? n : starts[0] + n);
      int rot = 0;  // chart of the first face -> chart of the current face
      int h = ring[starts[s]];
      const int axis0 = axis_of(uv[HalfedgeMesh::next(h)] - uv[h]);
      for (int i = starts[s]; i < end; ++i) {
        h = ring[i % n];
        sec.uv_angle += corner_angle(uv, h);
        ++sec.num_corners;
        if (i + 1 < end) {  // cross the interior edge prev(h) into the next corner's face
          const int hp = HalfedgeMesh::prev(h), e = topo.edge(hp);
          rot += topo.edge_h0(e) == hp ? map.edge_rotation[e] : -map.edge_rotation[e];
        }
      }
      const int hp = HalfedgeMesh::prev(h);  // closing edge, in the chart of the last face
      const int axis1 = axis_of(uv[HalfedgeMesh::next(hp)] - uv[hp]);
      sec.same_axis = ((axis1 + mod4(rot)) % 2) == axis0;
      const int kmin = sec.same_axis ? 2 : 1;
      min_sum += kmin;
      parity += kmin;
      if (sec.uv_angle < 0.25 * M_PI) ++rep.num_collapsed_sectors;
      fv.sectors.push_back(sec);
    }
    fv.feasible = min_sum <= fv.total_quarters && (fv.total_quarters - parity) % 2 == 0;
    if (fv.feasible) continue;
    if (rep.messages.size() < 8) {
      std::ostringstream os;
      os << "vertex " << v << " (cone index " << map.vertex_index_quarters[v] << "/4, angle " << fv.total_quarters
         << " quarter turns): " << fv.sectors.size() << " feature sectors need at least " << min_sum
         << " quarter turns with parity " << parity % 2 << "; sectors (same axis?, input angle in quarters):";
      for (const auto& sec : fv.sectors)
        os << " (" << (sec.same_axis ? "same" : "cross") << ", " << sec.uv_angle / (0.5 * M_PI) << ")";
      rep.messages.push_back(os.str());
    }
    rep.infeasible.push_back(std::move(fv));
  }
  return rep;
}

}  // namespace rsp::quantize
