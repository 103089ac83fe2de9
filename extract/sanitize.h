// Sanitization of an integer-grid map before extraction (design/QUANTIZE_EXTRACT.md 2.5, 6.5 step 1):
// verify the integer transitions against the corner uvs, snap feature/boundary iso-lines, apply
// QEx's consistent truncation so that every vertex's corner uvs are related *exactly* (bitwise) by
// the integer transitions, put interior cones on the exact fixed point of their holonomy, and take
// an exact orientation census of the uv triangles.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/halfedge.h"
#include "extract/transition_ops.h"
#include "quantize/integer_grid_map.h"

namespace rsp::extract {

struct SanitizeOptions {
  double transition_tolerance = 1e-6;  // max |T_e(uv_left) - uv_right| per edge endpoint (uv units)
  double snap_tolerance = 1e-4;        // feature/boundary iso-coordinates this close to an integer snap
};

struct SanitizedMap {
  std::vector<Eigen::Vector2d> corner_uv;  // #H: exact, consistent corner uvs
  std::vector<int> face_orientation;       // #F: exact sign of the uv triangle (+1, -1, 0)
  int num_positive = 0, num_negative = 0, num_degenerate = 0;
  int first_negative = -1, first_degenerate = -1;  // face ids (or -1)
  double max_transition_residual = 0.0;    // before sanitization
  double max_corner_shift = 0.0;           // max |sanitized - input| over corners
  int num_snapped = 0;                     // iso-coordinates snapped to integers
  std::vector<int> vertex_holonomy_rotation;  // #V: rotation of the ccw holonomy (0 on the boundary)
  double uv_area = 0.0;                    // sum of signed uv triangle areas (= #quads for a valid IGM)
};

// Transition that maps chart(face(h)) to chart(face(twin(h))) (h must have a twin).
GridTransition transition_across(const quantize::IntegerGridMap& igm, const core::HalfedgeMesh& topo,
                                 int h);

// Throws Error(bad_input_data) on array sizes that do not match the mesh, Error(stage_failed) when
// a transition does not match the uvs, a regular vertex has a non-trivial holonomy, or sanitization
// would move a corner by more than the tolerances allow. Messages name the edge / vertex.
SanitizedMap sanitize_map(const quantize::IntegerGridMap& igm, const core::HalfedgeMesh& topo,
                          const SanitizeOptions& options = {});

}  // namespace rsp::extract
