// Quality report of a parameterization (paper 6.3 / Fig. 24; issue 4). Field names are the report
// keys (the pipeline writes them as JSON). Per face, with J the 2x2 Jacobian of f in the face basis
// and (Y1, Y2) = columns of J^-1 (3D images of the u and v axes), X^theta = (X1, X2) the frame:
//   non-orthogonality  |angle(Y1, Y2) - 90 deg|
//   integration error  || (e^{u+v} Y1, e^{u-v} Y2) - (X1, X2) ||_F   (u, v: corner means, signed v)
//   angle deviation    |angle between X1 and the rotation closest to (Y1, Y2)|   (deg)
//   scale deviation    |u - u_f|, stretch deviation |v - v_f| with u_f = -(log|Y1| + log|Y2|)/2,
//                      v_f = -(log|Y1| - log|Y2|)/2
//   area distortion    |log(A_uv / A_3d) - log(sum A_uv / sum A_3d)|
// "_l2" = area-weighted l2 norm sqrt(sum A e^2 / sum A), "_mean" = area-weighted mean, "_max" = max.
// Per-face metrics skip flipped and degenerate triangles (they are counted instead).
#pragma once
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/frame_field/frame_field.h"
#include "stages/integrate/integrate.h"

namespace rsp::stages {

struct ParamReport {
  int num_faces = 0;
  int flipped_triangles = 0;     // exact orientation < 0 in uv
  int degenerate_triangles = 0;  // exact orientation == 0 in uv
  double nonorthogonality_l2_deg = 0, nonorthogonality_mean_deg = 0, nonorthogonality_max_deg = 0;
  double integration_error_l2 = 0;
  double angle_deviation_l2_deg = 0;
  double scale_deviation_l2 = 0;
  double stretch_deviation_l2 = 0;
  double area_distortion_l2 = 0;
  double edge_vector_error = 0;    // relative cotan-weighted misfit of df against mu (from integrate)
  double seam_residual = 0;        // relative to the uv extent (from integrate)
  double alignment_residual = 0;   // relative to the uv extent (from integrate)
  double uv_extent = 0;
};

ParamReport compute_param_report(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                 const FrameField& field, const Parameterization& param,
                                 const std::vector<double>& u, const std::vector<double>& v,
                                 const std::vector<double>& theta);

// Per-face exact orientation of the uv triangle (+1, 0, -1), #F.
std::vector<int> uv_orientations(const Parameterization& param, int num_faces);

}  // namespace rsp::stages
