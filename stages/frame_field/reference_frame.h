// Reference frame X0 from a cross field (design/RSP_MATH.md section 3.4, paper 5.3.1):
// BFS labelling of per-face representatives so that every jump lies on a non-tree edge, then
// per edge the jump k_e and matched connection omega0_e (RSP_MATH 2), corner sign bits s_c
// (paper Eq. 20), cone indices from omega0 and the angle defect (never from jumps), odd cones.
#pragma once
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

// face_cross_angle: #F, angle of any one of the four cross directions in each face basis (xi_f).
// edge_constrained: #E (or empty = none), 1 on feature / boundary edges; faces next to one are
//                   marked face_fixed (theta fixed there by the rsp stage, RSP_MATH 3.3).
// seed_face: root of the BFS labelling; phi there is the representative of xi in (-pi/4, pi/4],
//            so the result does not depend on which representatives the caller passed.
// Boundary vertices: vertex_index = (K_i + sum of +-omega0 over the interior edges crossed in the
//   ccw corner walk) / (2 pi), with K_i = pi - sum of angles (the boundary turning). For a field
//   aligned with the boundary this is a multiple of 1/4 (e.g. +1/4 at a convex 90 degree corner),
//   and the sum over all vertices equals the Euler characteristic.
// Indices within 1e-6 of a multiple of 1/4 are snapped to it (interior ones always are, up to
// round-off); `cones` lists interior vertices with nonzero index, `boundary_cones` boundary ones.
// Corner-sign walk start (where an odd cone's sign cut lies): after a constrained edge on a constraint,
//   chosen by geometry (largest corner angle, longest outgoing halfedge, smallest outgoing direction);
//   canonical_cuts: the same rule for an odd cone off the constraints whose whole ring is fixed (rsp
//   leaves it unpinned, so its cut enters the problem: vertex-order independence, issue 8); elsewhere
//   the first ring corner (a pinned odd cone has v = 0; other vertices only flip the sign of v_i).
// Throws Error(bad_input_data) on size mismatches or a mesh with more than one component.
FrameField build_reference_frame(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                 const std::vector<double>& face_cross_angle,
                                 const std::vector<char>& edge_constrained, int seed_face = 0,
                                 bool canonical_cuts = true);

}  // namespace rsp::stages
