// Stage `extract`: QEx-style contouring of an integer-grid map into a pure, manifold quad mesh
// (design/QUANTIZE_EXTRACT.md sections 2, 6.5, 6.7, 7 level 3, 8.1).
//
// Algorithm: sanitize (exact consistent truncation) -> grid vertices owned by exactly one simplex
// (face interior / edge interior / mesh vertex, exact orient2d) -> ccw local outgoing directions
// (expected count at interior vertices from the cone index, never from angle sums) -> trace every
// direction triangle by triangle across the integer transitions (symbolic perturbation of the path
// to one side makes the exit edge unique when it passes through mesh vertices) -> symmetric
// connections -> faces by the left-turn rule -> manifold assembly (every rejected face logged) ->
// validation. Either a valid pure quad mesh is returned or Error(stage_failed) is thrown.
//
// Imperfect maps (section 7): degenerate (zero-area, collinear) uv triangles are handled exactly:
// their grid points belong to the edges and vertices of the line they collapse to (one grid vertex
// per point, aliased on every edge through it), traces cross them, and directions along them are
// traced in the neighbouring positive triangles. Degenerate triangles with two equal corners are
// supported only when they touch no grid point. Folds without grid points are traced through
// (QEx's fold-over rule). When that fails (e.g. a fold covers grid points, which it duplicates),
// the fold regions are re-triangulated in uv (extract/fold_repair.h), which merges the copies, and
// the extraction is repeated on the repaired map; regions at cones or across features are cut into
// sectors first.
//
// After extraction, quads whose 3D corners are non-convex (scaled Jacobian < 0, which the map can
// produce next to cones) are repaired by moving vertices on the surface (extract/untangle_quads.h).
#pragma once
#include <string>
#include <vector>

#include "extract/quad_mesh.h"
#include "quantize/integer_grid_map.h"

namespace rsp::extract {

struct ExtractOptions {
  bool allow_folds = true;             // trace through negatively oriented uv triangles (QEx fold-over
                                       // strategy) when no grid point lies in a fold; false: any
                                       // negative triangle fails the stage
  double transition_tolerance = 1e-6;  // max mismatch of the uvs across an edge under its transition
  double snap_tolerance = 1e-4;        // feature/boundary iso-coordinates within this of an integer snap
  int max_trace_steps = 100000;        // triangles crossed by one grid edge before giving up
  bool require_uv_area_match = true;   // fail unless #quads == sum of uv triangle areas (8.1)
  bool repair_folds = true;            // with allow_folds: when the fold-tolerant extraction fails,
                                       // re-triangulate the fold regions in uv (extract/fold_repair.h)
                                       // so that grid points duplicated by a fold are merged, and retry
  int fold_repair_rings = 4;           // growth rings tried per fold region
  bool dissolve_folded_cone_cells = true;  // a cone of index +3/4 (valence 1) has one grid cell folded
                                       // onto itself ([x y c y]); no pure quad mesh can hold it: remove
                                       // that cell, its glued corner y (now valence 2) takes the cone's
                                       // place (QEx face split, extract/cone_cells.h); #quads = uv area
                                       // - removed cells. false: such a cell fails the stage
  bool fix_inverted_quads = true;      // move the vertices of inverted quads (scaled Jacobian < 0) on the
                                       // surface / their feature curve until they are convex
                                       // (extract/untangle_quads.h); cones and feature corners stay
  double fix_inverted_target = 0.2;    // scaled Jacobian the moved vertices' quads are pushed towards
  bool relax_collapsed_quads = true;   // with fix_inverted_quads: quads still below
                                       // relax_collapsed_threshold afterwards (collapsed cells at cones)
                                       // are opened by relaxing all movable vertices within a few rings
                                       // together on the surface (extract/relax_collapsed.h)
  double relax_collapsed_threshold = 0.174;  // scaled Jacobian below which a quad seeds the relaxation
                                       // (sin 10 deg: a planar quad with a corner outside (10, 170) deg)
  std::string failure_output_prefix;   // if set and the stage fails: writes <prefix>_partial.obj
                                       // (the accepted quads over all grid vertices; rejected faces
                                       // and holes are listed in the report) and <prefix>_report.txt
};

// When num_fold_regions_repaired > 0, every field describes the extraction of the repaired map.
struct ExtractReport {
  int num_faces_positive = 0, num_faces_negative = 0, num_faces_degenerate = 0;  // uv orientation census
  double max_transition_residual = 0.0;  // before sanitization (uv units)
  double max_corner_shift = 0.0;         // sanitization displacement (uv units)
  int num_snapped = 0;                   // iso-coordinates snapped
  double uv_area = 0.0;                  // sum of uv areas (expected #quads)
  int grid_vertices_on_face = 0, grid_vertices_on_edge = 0, grid_vertices_on_vertex = 0;
  int num_local_edges = 0;               // traced directions (= 2 x grid edges)
  long long num_trace_steps = 0;         // triangles crossed in total
  int num_traces_through_folds = 0;      // traces that crossed a negative triangle
  int num_fold_regions_repaired = 0;     // fold regions re-triangulated before extraction (0: none)
  int num_fold_faces_replaced = 0;       // input faces inside those regions
  bool fold_repair_sectors = false;      // the regions were cut into sectors at cones / features
  int num_walks = 0;                     // faces + output boundary loops found by the left-turn rule
  int num_faces_rejected = 0;
  std::vector<std::string> rejected_faces;  // one line per rejected face (grid vertex ids, reason)
  int num_quads = 0;
  int num_cone_cells_dissolved = 0;      // folded cells at valence-1 cones removed (cone_cells.h)
  int num_output_boundary_loops = 0;
  int num_holes = 0;                     // output boundary loops not on the input boundary (8.1)
  int euler_input = 0, euler_output = 0;
  int boundary_loops_input = 0;
  int num_cones = 0;                     // interior vertices with index != 0
  int cone_valence_mismatches = 0;
  // Quads with scaled Jacobian < 0 (quad_metrics.h) as extracted and after the repair
  // (fix_inverted_quads; equal when it is off).
  int num_inverted_quads = 0, num_inverted_quads_after_fix = 0;
  double min_scaled_jacobian = 1.0, min_scaled_jacobian_after_fix = 1.0;
  int fix_vertices_moved = 0;
  double fix_max_displacement = 0.0;
  // relax_collapsed_quads (after the one-vertex repair; the *_after_fix fields include it):
  int relax_seed_quads = 0;              // quads below relax_collapsed_threshold (0: not run)
  int relax_rings = 0;                   // region size kept (0: no improvement found)
  int relax_vertices_moved = 0;
  double relax_max_displacement = 0.0;
  double min_scaled_jacobian_before_relax = 1.0;
  std::vector<std::string> errors;       // why the stage failed (empty on success)
  std::string summary(bool with_rejected_faces = true) const;  // multi-line report, ends with a newline
};

struct ExtractResult {
  QuadMesh mesh;
  ExtractReport report;
};

// igm.mesh must be a valid manifold triangle mesh; 3D positions of quad vertices come from
// barycentric interpolation in the owning simplex (user units of igm.mesh), except the vertices
// moved by fix_inverted_quads (still on igm.mesh).
// Throws Error(stage_failed) with a specific message when no valid pure quad mesh can be built;
// Error(bad_input_data) when the map's arrays do not fit its mesh.
ExtractResult extract_quad_mesh(const quantize::IntegerGridMap& igm, const ExtractOptions& options = {});

}  // namespace rsp::extract
