// Repair of inverted quads after extraction (issue 6 "inverted quads"): a quad whose 3D corners are
// non-convex (scaled Jacobian < 0, quad_metrics.h) although its uv image is a unit square. At 4k
// quads this happens next to cones where the integer-grid map is strongly non-uniform (a cell of
// the cone spans a much larger 3D angle than the others, or a 3-5 cone pair sits on diagonal
// corners of one cell), never because of the lift (quad vertices are exact images of grid points).
//
// Only the movable vertices (surface_constraint.h: free ones on the surface, curve ones on their
// feature curve; cones, feature corners and irregular vertices stay) of the inverted quads are
// moved, then their neighbours if that is not enough (up to `rings`). Each move is a
// derivative-free search (16 tangent directions x 4 step lengths, projected back onto the
// surface / curve) that maximizes the minimum scaled Jacobian over the vertex's quads; a move is
// kept only if that minimum grows. Connectivity never changes.
#pragma once
#include <vector>

#include "core/mesh.h"
#include "extract/quad_mesh.h"

namespace rsp::extract {

struct UntangleOptions {
  double target = 0.2;  // stop moving a vertex once all its quads reach this scaled Jacobian
  int rings = 2;        // neighbour rings of the inverted quads that may move
  int max_sweeps = 30;  // sweeps over the moving vertices per ring
};

struct UntangleReport {
  int inverted_before = 0, inverted_after = 0;  // quads with scaled Jacobian < 0
  double min_scaled_jacobian_before = 1.0, min_scaled_jacobian_after = 1.0;
  int vertices_moved = 0;
  double max_displacement = 0.0;  // user units
};

// surface, surface_edge_feature, fixed_surface_vertices: as smooth_quad_mesh. Moves qm.vertices
// in place; does nothing when no quad is inverted.
UntangleReport untangle_inverted_quads(QuadMesh& qm, const core::Mesh& surface,
                                       const std::vector<char>& surface_edge_feature,
                                       const std::vector<int>& fixed_surface_vertices,
                                       const UntangleOptions& options = {});

}  // namespace rsp::extract
