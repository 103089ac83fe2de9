// Refinement for alignment constraints (RSP_MATH 3.3, pitfall 9; authors' preprocessing):
// 1. every triangle with two or three constrained edges is split at its barycentre (1 -> 3);
// 2. every free edge whose endpoints both lie on constrained edges is split at its midpoint
//    (its two triangles 1 -> 2 each);
// 3. every sector between two consecutive constrained edges at a vertex that is narrower than
//    wedge_split_angle_deg and has fewer than 4 triangles gets one more triangle per triangle: the
//    edge opposite the vertex is split at its midpoint (so frame_field can turn the cross a quarter
//    across the sector, stages/frame_field/wedge_turns.h). <= 0 disables.
// Constrained edges are never split, so they keep their (original) vertex pairs; new vertices are
// appended after the existing ones, existing positions are unchanged.
#pragma once
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace rsp::stages {

struct RefineResult {
  core::Mesh mesh;
  int barycentre_splits = 0;
  int midpoint_splits = 0;
  int wedge_splits = 0;      // pass 3 edge splits
};

// constrained: undirected vertex pairs (min, max), sorted ascending, all edges of `mesh`.
RefineResult refine_for_constraints(const core::Mesh& mesh,
                                    const std::vector<std::pair<int, int>>& constrained,
                                    double wedge_split_angle_deg = 45.0);

}  // namespace rsp::stages
