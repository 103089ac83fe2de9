// Stage `frame_field`: cross field on the feature mesh, then the reference frame X0 with jumps,
// omega0, corner signs and cones (paper 5.3, 6.1.1; RSP_MATH 2, 3.4).
#pragma once
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/features/feature_mesh.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

enum class FrameFieldMode {
  smooth,            // smoothest field (Knoppel et al. 2013) aligned to constrained edges
  curvature,         // principal curvature directions (not implemented yet: throws bad_config)
  prescribed_cones,  // trivial connection with user cones (not implemented yet: throws bad_config)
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
};

struct FrameFieldReport {
  std::string mode;
  int num_fixed_faces = 0;
  int num_conflicting_faces = 0;     // faces with 2+ constrained edges (unrefined input)
  int power_iterations = 0;
  double energy = 0.0;               // cross_field_energy of the field
  double max_alignment_error = 0.0;  // radians, over constrained edges (mod pi/2)
  int num_jumps = 0;                 // edges with k_e != 0
  int num_cones = 0;                 // interior cones
  int num_odd_cones = 0;
  int num_boundary_cones = 0;
  double index_sum = 0.0;            // sum of all vertex indices (= Euler characteristic)
  std::string solver_backend;
  double seconds = 0.0;
};

// Throws Error(bad_config) for an unimplemented mode, Error(bad_input_data) for a mesh the
// reference frame cannot be built on (several components), Error(stage_failed) on solver failure.
FrameField compute_frame_field(const FeatureMesh& feature_mesh, const FrameFieldOptions& options = {},
                               FrameFieldReport* report = nullptr);

// Writes an OBJ for inspection: per face two crossing segments (X1 and X2 of X0, length
// `scale` times the mean edge length) around the centroid as "l" records in group "cross",
// and the cones as "p" records in groups "cone_<4*index>" (e.g. cone_1 for index +1/4).
void write_frame_field_obj(const std::string& path, const core::Mesh& mesh, const FrameField& field,
                           double scale = 0.4);

}  // namespace rsp::stages
