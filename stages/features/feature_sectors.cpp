#include "stages/features/feature_sectors.h"

namespace rsp::stages {

std::vector<FeatureSector> feature_sectors(const core::HalfedgeMesh& topo, const std::vector<double>& corner_angle,
                                           const std::vector<char>& edge_constrained) {
  std::vector<FeatureSector> out;
  if (edge_constrained.empty()) return out;
  for (int v = 0; v < topo.num_vertices(); ++v) {
    const int* ring = topo.vertex_corners_begin(v);
    const int deg = static_cast<int>(topo.vertex_corners_end(v) - ring);
    // A boundary ring starts at its outgoing boundary halfedge: walked once from there when that
    // edge is constrained; otherwise the vertex is skipped (its sectors are not closed).
    int start = -1;
    for (int j = 0; j < deg && start < 0; ++j)
      if (edge_constrained[topo.edge(ring[j])]) start = j;
    if (start < 0 || (topo.is_boundary_vertex(v) && start != 0)) continue;
    FeatureSector sector;
    sector.vertex = v;
    for (int s = 0; s < deg; ++s) {
      const int c = ring[(start + s) % deg];
      sector.corners.push_back(c);
      sector.angle += corner_angle[c];
      if (!edge_constrained[topo.edge(core::HalfedgeMesh::prev(c))]) continue;
      out.push_back(sector);
      sector.corners.clear();
      sector.angle = 0.0;
    }
  }
  return out;
}

}  // namespace rsp::stages
