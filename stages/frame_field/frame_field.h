// Artifact of the `frame_field` stage: the reference frame X0 in the conventions of
// design/RSP_MATH.md sections 2 and 3.4. Consumed by `rsp`, `cut` and `integrate`.
#pragma once
#include <vector>

namespace rsp::stages {

struct FrameField {
  std::vector<double> face_angle;        // #F: phi_f, ccw angle of X1^0 in the face basis b1, b2
                                         //     (BFS-labelled representative, RSP_MATH 3.4)
  std::vector<int> edge_jump;            // #E: k_e in {-2..2} quarter turns f0 -> f1 (0 on boundary)
  std::vector<double> edge_omega0;       // #E: matched connection angle in (-pi/4, pi/4] (0 on boundary)
  std::vector<char> edge_in_tree;        // #E: 1 if the BFS labelling tree crosses e (then k_e = 0)
  std::vector<signed char> corner_sign;  // #H (= 3 #F): s_c in {+1, -1}, corner value v_i^f = s_c v_i
  std::vector<double> vertex_index;      // #V: cone index (multiples of 1/4), from omega0 and the
                                         //     angle defect only, never from jumps
  std::vector<char> vertex_odd_cone;     // #V: interior vertex whose ring sign product is -1
  std::vector<int> cones;                // interior vertices with index != 0, ascending
  std::vector<char> face_fixed;          // #F: theta fixed there (face next to a constrained edge)
  std::vector<int> boundary_cones;       // boundary vertices with index != 0 (e.g. +1/4 at a convex
                                         //     90 degree corner of a boundary-aligned field), ascending
  int seed_face = 0;                     // root of the BFS labelling (phi_seed = representative in (-pi/4, pi/4])
  std::vector<double> vertex_curvature_aspect;  // #V in `curvature` mode, empty otherwise: target v0_i
                                         //     = +-1/2 log r, r = |k_max / k_min| (paper 6.4.2), in the
                                         //     convention of the solver's v (corner value s_c v0_i);
                                         //     + when X1 runs along the k_max direction. r is
                                         //     regularised and clamped (k_min = 0 on a cylinder):
                                         //     r = min((|k_max| + e) / (|k_min| + e), max_curvature_aspect),
                                         //     curvatures at total area 1 (curvature_field.h)
};

}  // namespace rsp::stages
