// Feature-preserving isotropic remeshing before feature detection (issue 8): raw CAD tessellations
// (STL exports of the ABC parts: up to 99% of the triangles have a corner below 1 degree) make the
// rsp integrability rows so ill-conditioned that the solve stalls. The remesher (CGAL PMP
// isotropic_remeshing) keeps the constrained edges as polylines (their vertices slide along them and
// are put back onto the input's finely sampled polylines afterwards: feature_curve_putback.h),
// never moves the given fixed vertices (feature corners) and projects every vertex onto the input.
#pragma once
#include <array>
#include <vector>

#include "core/mesh.h"

namespace rsp::stages {

// Fraction of the faces whose smallest corner angle is below min_angle_deg (0 for an empty mesh).
double sliver_fraction(const core::Mesh& mesh, double min_angle_deg);

struct RemeshResult {
  core::Mesh mesh;                                  // remeshed surface, same topology as the input
  std::vector<std::array<int, 2>> constrained_edges;  // vertex pairs (min, max) of the output: the
                                                      // input's constrained polylines, resampled
  double max_distance = 0.0;  // symmetric max distance between input and output (vertices and face
                              // centroids of each to the other surface), as a fraction of the bbox diagonal
  int vertices_off_curves = 0;  // constrained vertices not put back onto the input's curves (a flip or a
                                // move above half the target edge length would have been needed)
  int vertices_on_coarse_curves = 0;  // constrained vertices left where the remesher put them because the
                                      // input curve turns by more than putback_max_turn_deg there
};

// constrained_edges: vertex pairs of `mesh` (boundary edges are always kept as polylines too);
// fixed_vertices: never moved nor removed (feature corners). target_faces sets the target edge length
// sqrt(4 A / (sqrt(3) target_faces)) of an equilateral triangulation of the area A. Throws
// Error(internal) when the mesh cannot be converted (non-manifold) or the result's Euler
// characteristic differs from the input's. putback_max_turn_deg: a curve vertex is put back onto the
// input curve only where that turns by at most this much per input vertex (180: everywhere).
RemeshResult remesh_keeping_constraints(const core::Mesh& mesh, const std::vector<std::array<int, 2>>& constrained_edges,
                                        const std::vector<int>& fixed_vertices, int target_faces, int iterations,
                                        double putback_max_turn_deg = 10.0);

}  // namespace rsp::stages
