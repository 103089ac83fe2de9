// Refinement for alignment constraints (RSP_MATH 3.3, pitfall 9; authors' preprocessing):
// 1. every triangle with three constrained edges is split at its barycentre (1 -> 3); one with two
//    too if the angle between them is at least barycentre_min_apex_deg (0: always, the authors' rule),
//    else its free third edge is left to pass 2 (it joins two curve vertices), which splits it into two
//    triangles with one constrained edge each: at a narrow apex the barycentre leaves a cap between
//    itself and the apex (149 deg at a 23 deg apex, 154 deg after pass 3 on MAMBO M4's lens tips);
// 2. every free edge whose endpoints both lie on constrained edges is split at its midpoint
//    (its two triangles 1 -> 2 each);
// 3. every sector between two consecutive constrained edges at a vertex that is narrower than
//    wedge_split_angle_deg and has fewer than 4 triangles gets one more triangle per triangle: the
//    edge opposite the vertex is split at its midpoint (so frame_field can turn the cross a quarter
//    across the sector, stages/frame_field/wedge_turns.h). <= 0 disables.
// 4. flip_slivers: free edges of quads touching a new vertex are flipped while that raises the
//    minimum angle and keeps 1-3 (feature_refine_flips.h).
// Constrained edges are never split, so they keep their (original) vertex pairs; new vertices are
// appended after the existing ones, existing positions are unchanged.
#pragma once
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace rsp::stages {

struct RefineOptions {
  double wedge_split_angle_deg = 45.0;  // pass 3; <= 0 disables
  double barycentre_min_apex_deg = 0.0;   // pass 1 splits a triangle with two constrained edges at
                                          // its barycentre if their angle is >= this (0: always)
  bool flip_slivers = false;            // pass 4
  double flip_max_dihedral_deg = 1.0;   // pass 4: flipped pairs are within this of coplanar
  double flip_below_angle_deg = 180.0;  // pass 4: only quads with an angle below this (180: all)
};

struct RefineResult {
  core::Mesh mesh;
  int barycentre_splits = 0;
  int midpoint_splits = 0;
  int wedge_splits = 0;      // pass 3 edge splits
  int sliver_flips = 0;      // pass 4 edge flips
};

// constrained: undirected vertex pairs (min, max), sorted ascending, all edges of `mesh`.
RefineResult refine_for_constraints(const core::Mesh& mesh, const std::vector<std::pair<int, int>>& constrained,
                                    const RefineOptions& options);
// The default options with the given pass-3 angle.
RefineResult refine_for_constraints(const core::Mesh& mesh,
                                    const std::vector<std::pair<int, int>>& constrained,
                                    double wedge_split_angle_deg = 45.0);

}  // namespace rsp::stages
