// Sectors between consecutive constrained edges at a vertex (issue 4): used by the refinement of
// narrow sectors (feature_refine.h) and by frame_field's sector turns (wedge_turns.h).
#pragma once
#include <vector>

#include "core/halfedge.h"

namespace rsp::stages {

struct FeatureSector {
  int vertex = -1;
  std::vector<int> corners;  // ccw, from the corner after the first constrained edge
  double angle = 0.0;        // 3D angle alpha (radians)
};

// Closed sectors between two constrained edges (boundary edges count when flagged constrained; a
// boundary vertex whose outgoing boundary edge is not constrained has no closed sector).
// corner_angle: #H interior angles; edge_constrained: #E (empty: none).
std::vector<FeatureSector> feature_sectors(const core::HalfedgeMesh& topology, const std::vector<double>& corner_angle,
                                           const std::vector<char>& edge_constrained);

}  // namespace rsp::stages
