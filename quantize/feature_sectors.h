// Feature sectors at a vertex (QUANTIZE_EXTRACT.md 6.3 "features", 7 level 1): the corners between
// two consecutive feature/boundary edges around a vertex. In a fold-free aligned map a sector's uv
// angle is k pi/2 with k >= 1, k even when both bounding edges lie on the same axis (after the
// rotations across the sector's interior edges) and odd otherwise; all sectors of a vertex add up to
// the cone-index angle ((4 - q) interior, (2 - q) boundary, in quarters). A vertex where the minimal
// sectors already exceed that total (or the parity cannot match) cannot be made fold-free under the
// hard alignment constraints: the untangler must fail there, whatever it does.
#pragma once
#include <string>
#include <vector>

#include "quantize/seamless_map.h"

namespace rsp::quantize {

struct FeatureSector {
  int first_corner = -1;   // corner (halfedge id) at the start of the sector (ccw)
  int num_corners = 0;
  bool same_axis = false;  // both bounding edges on the same iso-line family
  double uv_angle = 0.0;   // sum of the signed corner angles in the input map
};

struct FeatureVertex {
  int vertex = -1;
  int total_quarters = 0;          // cone-index angle in quarter turns
  std::vector<FeatureSector> sectors;
  bool feasible = true;            // sum of minimal sector angles <= total with matching parity
};

struct FeatureSectorReport {
  std::vector<FeatureVertex> infeasible;  // vertices that cannot be fold-free under the constraints
  int num_feature_vertices = 0;           // vertices with >= 2 feature/boundary edges
  int num_collapsed_sectors = 0;          // sectors whose input uv angle is < pi/4 (folded or degenerate)
  std::vector<std::string> messages;      // first few, human readable
};

// Needs the map's edge_rotation, edge_feature (boundary edges always count) and cone indices.
FeatureSectorReport analyze_feature_sectors(const SeamlessMap& map);

}  // namespace rsp::quantize
