// Optional relaxation of an extracted quad mesh that keeps it on the input surface (issue 6;
// design/QUANTIZE_EXTRACT.md 6.6 "quad relaxation"). Off by default: the paper uses none.
//
// Gauss-Seidel sweeps of a damped uniform Laplacian, x <- x + step (mean(neighbours) - x):
// - fixed vertices (never move): cones and feature corners given by the caller, irregular
//   vertices (interior valence != 4, boundary valence != 3), vertices with 1 or >= 3 incident quad
//   feature edges;
// - curve vertices (exactly 2 incident quad feature edges): averaged over their two curve
//   neighbours, then projected onto the polyline of their input feature curve;
// - free vertices: averaged over their edge neighbours, then projected to the closest point of the
//   input surface (CGAL AABB tree).
// Each move backtracks (step, step/2, step/4) and is rejected unless it keeps every incident quad's
// scaled Jacobian (against the quad's normal before the move) above min(its value before,
// min_scaled_jacobian), does not raise the largest per-quad corner-angle deviation from 90 degrees
// over the incident quads, and lowers their sum. So the mesh's maximum and mean per-quad deviation
// (the metrics of quad_metrics.h) never grow.
#pragma once
#include <vector>

#include "core/mesh.h"
#include "extract/quad_mesh.h"

namespace rsp::extract {

struct SmoothOptions {
  int iterations = 0;                // Gauss-Seidel sweeps; 0 = off
  double step = 0.5;                 // relaxation factor in (0, 1]
  double min_scaled_jacobian = 0.2;  // moves may not push an incident quad corner below this (or its old value)
};

struct SmoothReport {
  int fixed_vertices = 0, curve_vertices = 0, free_vertices = 0;
  int num_curves = 0;                // input feature curves used
  long long moves_accepted = 0, moves_rejected = 0;
  double max_displacement = 0.0;     // largest total vertex displacement (user units)
  double max_surface_distance = 0.0; // of any vertex to the input surface after smoothing
  double max_curve_distance = 0.0;   // of any curve vertex to its feature curve after smoothing
};

// surface: the input triangle mesh (same units as qm). surface_edge_feature: #E of
// core::HalfedgeMesh(surface), 1 for feature/boundary edges (empty: boundary edges only).
// fixed_surface_vertices: surface vertex ids that must stay where they are if a quad vertex sits on
// them (via qm.vertex_source): cones and feature corners. Moves qm.vertices in place.
// Throws Error(bad_input_data) on sizes that do not fit.
SmoothReport smooth_quad_mesh(QuadMesh& qm, const core::Mesh& surface, const std::vector<char>& surface_edge_feature,
                              const std::vector<int>& fixed_surface_vertices, const SmoothOptions& options);

}  // namespace rsp::extract
