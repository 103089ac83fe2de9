// Quality metrics of an extracted quad mesh against its input triangle mesh (issue 6 "metrics.json";
// design/QUANTIZE_EXTRACT.md 8.3). Plain struct; serialization is the pipeline's job.
#pragma once
#include <vector>

#include "core/mesh.h"
#include "extract/quad_mesh.h"

namespace rsp::extract {

struct MetricsOptions {
  int target_faces = 0;                // requested quad count (0: none; face_count_ratio = 0)
  double histogram_bin_degrees = 5.0;  // bin width of the corner-angle-deviation histogram (0..90 deg)
  double sample_spacing = 0.002;       // surface sample spacing for distances, fraction of bbox diagonal
  int max_samples_per_triangle = 300;  // cap per triangle (long thin triangles)
  long long max_distance_samples = 200000;  // per direction; the spacing widens to stay below
  double feature_tolerance = 1e-3;     // feature covered if within this * bbox diagonal of a quad edge
};

struct QuadMetrics {
  int num_faces = 0;
  int target_faces = 0;
  double face_count_ratio = 0.0;       // num_faces / target_faces (0 without a target)
  double quad_fraction = 0.0;          // faces that are quads with 4 distinct vertices
  int num_vertices = 0;
  int interior_vertices = 0, boundary_vertices = 0;
  int interior_irregular = 0;          // interior vertices with valence != 4
  int boundary_irregular = 0;          // boundary vertices with valence != 3
  // Per quad: max over its 4 corners of |corner angle - 90 deg|, corner angle measured in 3D between
  // the two edges at the corner. Statistics over quads, in degrees.
  double angle_deviation_median = 0.0, angle_deviation_mean = 0.0, angle_deviation_p95 = 0.0,
         angle_deviation_max = 0.0;
  std::vector<int> angle_deviation_histogram;  // counts per bin [i w, (i+1) w), last bin includes 90
  double angle_histogram_bin_degrees = 5.0;
  // Scaled Jacobian per quad (quad_scaled_jacobian below); min and mean over quads, and the number
  // of inverted quads (scaled Jacobian < 0: a reflex or folded corner).
  double scaled_jacobian_min = 0.0, scaled_jacobian_mean = 0.0;
  int num_inverted_quads = 0;
  // Distances as fractions of the input bounding-box diagonal (surface sampling + exact
  // point-triangle distance through a CGAL AABB tree).
  double hausdorff = 0.0;              // two-sided: max of the two one-sided values
  double hausdorff_quad_to_input = 0.0, hausdorff_input_to_quad = 0.0;
  double mean_distance = 0.0;          // average of the two area-weighted one-sided means
  double vertex_distance_max = 0.0;    // max distance of a quad vertex to the input surface (8.1: ~0)
  double bbox_diagonal = 0.0;          // of the input, user units
  // Fraction of input feature length within feature_tolerance * diagonal of some quad edge
  // (1 when the input has no features; feature_length = 0 then).
  double feature_coverage = 1.0;
  double feature_length = 0.0;
  int euler_input = 0, euler_output = 0;
  int boundary_loops_input = 0, boundary_loops_output = 0;
};

// Scaled Jacobian of the quad P0 P1 P2 P3 as Verdict defines it (C. Stimpson et al., "The Verdict
// Geometric Quality Library", SAND2007-2853, quad scaled Jacobian; VTK V_QuadMetric.cpp,
// signed_corner_areas): min over the corners i of (P[i+1]-P[i]) x (P[i-1]-P[i]) . n / (|..| |..|), n the
// unit normal of the principal axes (P1+P2-P0-P3) x (P2+P3-P0-P1) = 2 (P2-P0) x (P3-P1), i.e. the
// Newell normal. Planar convex quad: min sine of its corner angles; a reflex corner (arrow quad) or
// a folded (self-intersecting) quad gives < 0. A zero-length edge counts as -1 at its corners.
double quad_scaled_jacobian(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& p3);

// input_edge_feature: per edge of core::HalfedgeMesh(input) (may be empty: no features).
// Quads are triangulated along the diagonal 0-2 for distance queries.
QuadMetrics compute_quad_metrics(const QuadMesh& quads, const core::Mesh& input,
                                 const std::vector<char>& input_edge_feature = {},
                                 const MetricsOptions& options = {});

}  // namespace rsp::extract
