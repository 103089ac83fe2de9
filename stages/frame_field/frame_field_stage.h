// Stage `frame_field`: cross field on the feature mesh, then the reference frame X0 with jumps,
// omega0, corner signs and cones (paper 5.3, 6.1.1; RSP_MATH 2, 3.4).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/features/feature_mesh.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

enum class FrameFieldMode {
  smooth,            // smoothest field (Knoppel et al. 2013) aligned to constrained edges
  curvature,         // principal curvature directions (Cohen-Steiner & Morvan 2003) smoothed by
                     // curvature-dependent diffusion (paper 6.4.2), plus vertex_curvature_aspect
  prescribed_cones,  // trivial connection with the user's cones (Crane et al. 2010); no feature
                     // alignment (needs align_to_features = false when the mesh has constrained edges)
};
const char* frame_field_mode_name(FrameFieldMode mode);

struct FrameFieldOptions {
  FrameFieldMode mode = FrameFieldMode::smooth;  // how the cross field is computed
  bool align_to_features = true;     // fix faces next to constrained edges to the edge direction
                                     // (false: free field, and no face_fixed either)
  int max_power_iterations = 30;     // inverse power iterations (no constraints)
  double power_tolerance = 1e-6;     // relative change of the Rayleigh quotient to stop
  int smoothing_steps = 0;           // heat-flow normalisation steps after the solve
  double smoothing_time = 1e-3;      // diffusion time per step, relative to the total area
  int seed_face = 0;                 // root of the BFS labelling
  bool canonical_odd_cone_cuts = true;  // odd cones off the constraints whose ring is fixed get their sign
                                     // cut at a corner chosen by geometry, not by the corner numbering
                                     // (build_reference_frame; vertex-order independence, issue 8)
  double wedge_turn_angle_deg = 45.0;  // narrow sectors between constrained edges turn a quarter
                                     // (wedge_turns.h); <= 0 disables
  bool round_sector_turns = true;    // smooth mode: a sector whose matched quarter turns q are clearly
                                     // worse than max(1, round(alpha / 90 deg)) (deviation larger by
                                     // > 10 deg, or q < 1) gets that q prescribed, then the field is re-solved
  // curvature mode (curvature_field.h)
  double curvature_diffusion_time = 1e-3;    // implicit diffusion time, relative to the total area
  double curvature_gaussian_epsilon = 1e-3;  // eps of the diffusion rate a = 1/(|K| + eps), area 1
  double curvature_aspect_epsilon = 0.05;    // regulariser of r = (|k_max| + e) / (|k_min| + e)
  double max_curvature_aspect = 10.0;        // clamp of r, so |v0| <= 1/2 log 10 = 1.151
  // prescribed_cones mode (trivial_connection.h)
  std::vector<std::array<int, 2>> cones;     // (vertex id, k): cone of index k/4 at that interior
                                             // vertex; on a closed mesh sum k must be 4 chi
};

struct FrameFieldReport {
  std::string mode;
  int num_fixed_faces = 0;
  int num_conflicting_faces = 0;     // faces with 2+ constrained edges (unrefined input)
  int num_narrow_sectors = 0;        // sectors between constrained edges < wedge_turn_angle_deg
  int num_turned_sectors = 0;        // of those, turned by a quarter (the rest collapse in uv)
  int num_wedge_faces = 0;           // inner faces of narrow sectors with a prescribed cross
  int num_sectors = 0;               // sectors between constrained edges
  int num_rounded_sectors = 0;       // sectors re-solved with a prescribed q (round_sector_turns)
  int num_unrounded_sectors = 0;     // sectors that needed it but have < 3 faces, or still differ
  int power_iterations = 0;
  double energy = 0.0;               // cross_field_energy of the field
  double max_alignment_error = 0.0;  // radians, over constrained edges (mod pi/2)
  int num_jumps = 0;                 // edges with k_e != 0
  int num_cones = 0;                 // interior cones
  int num_odd_cones = 0;
  int num_boundary_cones = 0;
  double index_sum = 0.0;            // sum of all vertex indices (= Euler characteristic)
  std::string solver_backend;
  double mean_anisotropy = 0.0;      // curvature mode: area-weighted mean face anisotropy in [0, 1]
  double max_abs_curvature_aspect = 0.0;  // curvature mode: max |v0|
  double max_connection_adjustment = 0.0; // prescribed_cones mode: max |x_e| (rad)
  int num_generator_rows = 0;        // prescribed_cones mode: homology / boundary-loop cycles
  double seconds = 0.0;
};

// Throws Error(bad_config) for invalid options (prescribed cones violating Poincare-Hopf, ...),
// Error(stage_failed) when a prescribed cone cannot be represented (adjustments >= pi/4 on a
// coarse ring: the matched field shows another index), Error(bad_input_data) for a mesh the
// reference frame cannot be built on (several components), Error(stage_failed) on solver failure.
FrameField compute_frame_field(const FeatureMesh& feature_mesh, const FrameFieldOptions& options = {},
                               FrameFieldReport* report = nullptr);

// Writes an OBJ for inspection: per face two crossing segments (X1 and X2 of X0, length
// `scale` times the mean edge length) around the centroid as "l" records in group "cross",
// and the cones as "p" records in groups "cone_<4*index>" (e.g. cone_1 for index +1/4).
void write_frame_field_obj(const std::string& path, const core::Mesh& mesh, const FrameField& field,
                           double scale = 0.4);

}  // namespace rsp::stages
