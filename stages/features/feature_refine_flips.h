// Edge flips after the constraint refinement (issue 8, feature_refine.h): the splits next to feature
// curves leave slivers (S22 face 15198: 164.8 / 7.4 / 7.8 deg; M4: 154 / 21 / 4.7 deg at the lens tips)
// whose free vertices hold the worst rows of the rsp solve. A free edge of a quad that touches a vertex
// made by the refinement is flipped when that raises the smaller of the two triangles' minimum angles
// (Lawson's max-min-angle flips, restricted so the refinement's guarantees still hold). Measured: M4
// fails -> 10 its, S26 17 -> 9 its, the 20 deg wedge disk of test_frame_field_wedges 78 -> 12 its, but
// M9 with inertia correction 26 -> 62 its (features.refine_flip_slivers, off by default); caps that hold
// a constrained edge cannot be flipped and stay (M4's 8 tip caps, S22 4 of 5).
//   - constrained edges are never flipped, vertices and positions are kept;
//   - no new triangle has two constrained edges, the new edge does not join two curve vertices;
//   - a sector between constrained edges keeps >= 3 faces at its vertex, >= min_wedge_faces when it is
//     narrower than wedge_angle (the quarter turn of stages/frame_field/wedge_turns.h needs them);
//   - the two triangles are within max_dihedral of coplanar and stay oriented like before;
//   - an interior vertex off the curves keeps >= 3 faces.
// Flips are taken worst quad first (smallest minimum angle, then the largest minimum angle after the
// flip, then the edge midpoint: geometry, not numbering), each re-checked against the current mesh, in
// sweeps until none is left.
#pragma once
#include <array>
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace rsp::stages {

struct RefineFlipOptions {
  double max_dihedral_deg = 1.0;     // faces of a flipped pair are within this of coplanar
  double wedge_angle_deg = 45.0;     // sectors narrower than this keep >= min_wedge_faces faces
  int min_wedge_faces = 4;
  double below_angle_deg = 180.0;    // only quads with an angle below this are flipped (180: all)
  int max_sweeps = 32;
};

// tris: #F triangles (ccw), modified in place (same face ids); pos: #V positions; constrained: sorted
// undirected vertex pairs (min, max); only quads with a vertex >= first_new_vertex are flipped.
// Returns the number of flips.
int flip_refined_slivers(std::vector<std::array<int, 3>>& tris, const std::vector<core::Vec3>& pos,
                         const std::vector<std::pair<int, int>>& constrained, int first_new_vertex,
                         const RefineFlipOptions& options = {});

}  // namespace rsp::stages
