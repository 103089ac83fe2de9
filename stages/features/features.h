// Stage `features`: constrained edges (sharp + boundary + user), feature curves and corners, and
// the refinement the alignment constraints need (paper 5.1.3, 6.1.1; RSP_MATH 3.3 and pitfall 9).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "stages/features/feature_mesh.h"

namespace rsp::stages {

struct FeaturesOptions {
  double sharp_angle_deg = 40.0;        // interior edge is sharp if its dihedral angle (between face
                                        // normals, 0 = flat) exceeds this; >= 180 disables detection
  double corner_turn_angle_deg = 60.0;  // a curve vertex where the curve turns by more than this
                                        // (180 - angle between its two edges) is a feature corner
  double min_curve_length = 0.0;        // drop non-boundary curves shorter than this fraction of
                                        // the bounding-box diagonal (0 keeps all)
  std::vector<std::array<int, 2>> user_feature_edges;  // extra constrained edges, vertex-id pairs
  std::string feature_edges_file;       // optional file of extra edges (see read_feature_edge_file)
  bool refine = true;                   // split triangles / edges so the constraints are compatible
};

struct FeaturesReport {
  int num_sharp_edges = 0;        // detected by the dihedral angle (input mesh)
  int num_boundary_edges = 0;     // input mesh
  int num_user_edges = 0;         // distinct user edges (input mesh)
  int num_dropped_curves = 0;     // curves shorter than min_curve_length
  int num_dropped_edges = 0;      // edges of those curves
  int num_barycentre_splits = 0;  // triangles with >= 2 constrained edges split at the barycentre
  int num_midpoint_splits = 0;    // free edges joining two constraint-curve vertices split
  int num_constrained_edges = 0;  // output mesh
  int num_curves = 0;             // output mesh
  int num_feature_corners = 0;    // output mesh
  int num_input_vertices = 0, num_input_faces = 0;
  int num_output_vertices = 0, num_output_faces = 0;
  double seconds = 0.0;
};

// mesh: #V by 3 / #F by 3, manifold, one component (throws Error(bad_input_data) otherwise, or
// when a user edge is not an edge of the mesh). Original vertices keep their ids and positions.
FeatureMesh detect_features(const core::Mesh& mesh, const FeaturesOptions& options = {},
                            FeaturesReport* report = nullptr);

// Recomputes curve ids and feature corners of `fm` from fm.edge_constrained (used by
// detect_features; public for tests and importers). turn_angle_deg as in FeaturesOptions.
void compute_feature_curves(FeatureMesh& fm, double corner_turn_angle_deg);

// Reads extra feature edges: lines "i j" (0-based vertex ids) and/or OBJ lines "l i j k ..."
// (1-based polylines, negative = relative to the vertices read so far); '#' comments, other OBJ
// records ignored. Throws Error(missing_input) / Error(bad_input_data) naming the line.
std::vector<std::array<int, 2>> read_feature_edge_file(const std::string& path);

// Writes the feature mesh as OBJ: v and f records, then one "l i j" per constrained edge grouped
// by curve ("g curve_<id>"), and feature corners as "p" records. Throws Error(io).
void write_feature_obj(const std::string& path, const FeatureMesh& fm);

}  // namespace rsp::stages
