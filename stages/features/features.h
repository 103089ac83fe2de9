// Stage `features`: constrained edges (sharp + boundary + user), feature curves and corners, and
// the refinement the alignment constraints need (paper 5.1.3, 6.1.1; RSP_MATH 3.3 and pitfall 9).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "stages/features/feature_mesh.h"

namespace rsp::stages {

// features.remesh (see FeaturesOptions::remesh).
enum class FeaturesRemesh { off, automatic, on };

struct FeaturesOptions {
  double sharp_angle_deg = 40.0;        // interior edge is sharp if its dihedral angle (between face
                                        // normals, 0 = flat) exceeds this; >= 180 disables detection
  double corner_turn_angle_deg = 60.0;  // a curve vertex where the curve turns by more than this
                                        // (180 - angle between its two edges) is a feature corner
  double min_curve_length = 0.0;        // drop non-boundary curves shorter than this fraction of
                                        // the bounding-box diagonal (0 keeps all)
  // Noise filter for sharp edges (issue 8). A *network* is a connected set of sharp edges (joined
  // at shared vertices; boundary and user edges are never filtered). Its *band* is the set of
  // other interior edges touching one of its vertices; a band edge is *noisy* if its dihedral
  // angle exceeds noise_angle_fraction * sharp_angle_deg. A network is kept iff
  //   length >= min_feature_length * bbox diagonal  and  noisy fraction of its band <= max_feature_noise.
  // CAD creases have flat surroundings (measured noisy fraction <= 0.028 on fandisk and all MAMBO
  // models, network lengths >= 0.139 diagonals except 3-edge specks); organic "sharp" edges sit
  // in bumpy surroundings (>= 0.157 on spot / elephant / bunny / armadillo for networks longer
  // than 0.1 diagonals) or are short.
  double min_feature_length = 0.1;      // fraction of the bounding-box diagonal; 0 keeps all
  double max_feature_noise = 0.08;      // in [0, 1]; 1 keeps all
  double noise_angle_fraction = 0.5;    // band edge is noisy above this fraction of sharp_angle_deg
  // Cusp corners (issue 8): where two constrained edges at a vertex bound a sector of faces whose
  // angle is below this, one of them (sharp, not boundary or user) is unflagged, so the curve ends
  // beside the other one instead of meeting it tangentially (a near-0-degree sector makes the aligned
  // rsp constraints nearly infeasible). 0 disables.
  double cusp_angle_deg = 15.0;
  // Cusp angle on a mesh remeshed for its slivers (remesh trigger "slivers", raw CAD tessellations; the
  // second pass): the remesher's near-equilateral triangles widen a narrow sector's first ring (abc5:
  // 1.4-degree horn tips measure 9.6-14.8 deg after
  // remeshing, and the sectors left at the tips' junctions 15.1-16.9 deg; the five rods with such a
  // sector needed 23-59 rsp its or failed, the five without converged in 5). The larger of this and
  // cusp_angle_deg is used there (measured: abc5 all ten rods 5-7 its at 18; abc3 / abc6 / abc8 / abc9
  // unchanged; not for the other triggers: M4's remeshed features change at 18); 0 (or cusp_angle_deg = 0):
  // cusp_angle_deg.
  double remesh_cusp_angle_deg = 18.0;
  // At a cusp, unflag the whole branch of the dropped edge up to its next junction or curve end, so
  // no curve is left dangling (measured: S5 and S9 converge in 9 and 7 its, but 224 / 244 sharp edges
  // are unflagged, and S26 no longer converges; hence off by default).
  bool cusp_drop_branch = false;
  // Without cusp_drop_branch, at a hairpin cusp (a vertex with exactly two constrained edges): the dropped
  // edge's curve is also unflagged onwards (through vertices with two constrained edges) while its far
  // vertex lies closer than this many mean constrained-edge lengths
  // to the kept curve, so the curve end left behind faces a sliver at least this wide (tangential
  // cusps, where fillet curves meet: the width grows quadratically from the cusp). 0: the cusp edge only.
  // Measured: S5 12 -> 50 unflagged edges, rsp fails -> 9 its; S9 18 -> 50 edges, 21 its; S26 unchanged.
  double cusp_trim_width = 1.0;
  // Also trim at junction cusps (3+ constrained edges at the cusp vertex), but only where the trimmed
  // chain reaches the trim width before a junction or curve end (else the cusp edge alone, as before).
  // Measured: S9 50 -> 60 unflagged edges (its four fillet junction cusps), rsp fails -> 7 its; S26 and
  // S24 unchanged (their junction curves stop short of the width); S25 26 -> 30.
  bool cusp_trim_junctions = true;
  // Cap flips before detection (feature_flips.h): an interior, non-user edge opposite a corner wider
  // than flip_obtuse_angle_deg is flipped if it is not locally Delaunay and its faces are within
  // flip_max_dihedral_deg of coplanar. >= 180 disables. Meshes without such caps are unchanged.
  double flip_obtuse_angle_deg = 150.0;
  double flip_max_dihedral_deg = 10.0;
  std::vector<std::array<int, 2>> user_feature_edges;  // extra constrained edges, vertex-id pairs
  std::string feature_edges_file;       // optional file of extra edges (see read_feature_edge_file)
  bool refine = true;                   // split triangles / edges so the constraints are compatible
  // Refinement shape (issue 8, feature_refine.h): the authors split every triangle with two constrained
  // edges at its barycentre; one whose two constrained edges meet at less than this angle gets its free
  // edge split instead (it joins two curve vertices), which leaves no cap between the barycentre and the
  // narrow apex (MAMBO M4's 23 deg lens tips: 154 deg caps). 0: the authors' rule. Off by default: with
  // refine_flip_slivers it gained no convergence (M4 converges with the flips alone, 10 its) and the
  // 20 deg wedge of FrameFieldWedges.NarrowSectorBecomesAQuadCorner then failed (line-search collapse).
  double refine_barycentre_min_apex_deg = 0.0;
  // After the splits, flip free edges near the new vertices while that raises the minimum angle and keeps
  // the refinement's guarantees (feature_refine_flips.h); pairs within this many degrees of coplanar,
  // only quads with an angle below refine_flip_below_angle_deg. Measured with the flips: M4 fails ->
  // 10 its, S26 17 -> 9 its, S22 / S24 / S5 / S7 / S8 / M1 / M2 / fandisk within one iteration. Off by
  // default: RspRobustness.MamboM9ConvergesWithInertiaCorrection then needs 62 its (53 with
  // refine_flip_below_angle_deg = 20) instead of 26, above its bound of 40. Lead's run at 4k (session 5,
  // same binary, flips on / off): mambo_S1_evocube converges only with them, but quantize then overshoots
  // more: S22 5717 / 4015 quads, M6 10926 / 8039, S31 22696 / 11443, S26 5749 / 5651, S8 5616 / 5576.
  bool refine_flip_slivers = false;
  double refine_flip_max_dihedral_deg = 1.0;
  double refine_flip_below_angle_deg = 180.0;
  // Feature-preserving isotropic remeshing before the refinement (feature_remesh.h, issue 8). auto: only
  // when more than remesh_trigger_fraction of the faces have a corner below remesh_trigger_angle_deg, or
  // when the narrow-strip trigger below fires (FeaturesReport::remesh_trigger says which)
  // (raw CAD tessellations: abc3 7.6%, abc5 99%, abc6 62%, abc8 8.9%, abc9 60%; every MAMBO model, spot,
  // fandisk 0%; camelhead 1.4%, cow 0.2%). The kept sharp edges (after the noise filter), the boundary and
  // the feature corners are preserved; cusp trimming, curve dropping and the refinement run on the
  // remeshed mesh. Not with user feature edges (their vertex ids refer to the input): auto skips, on fails.
  FeaturesRemesh remesh = FeaturesRemesh::automatic;
  int remesh_faces = 20000;                // target triangle count (the adapter scales it by a component's area share)
  int remesh_iterations = 3;               // CGAL isotropic_remeshing iterations
  // After remeshing, a curve vertex is put back onto the input curve (feature_curve_putback.h) only where
  // the input polyline turns by at most this much at the nearest segment's end points and their
  // neighbours: finely sampled curves (every ABC part: < 5 deg; the sliver cylinder 0.9 deg) are restored
  // exactly, coarse polygons (MAMBO M4 / M5: 212 / 430 curve vertices above 10 deg, up to 30) keep the
  // remesher's relaxed chords (the put-back there made new corners and rsp failed). 180: everywhere.
  double remesh_putback_max_turn_deg = 10.0;
  double remesh_trigger_angle_deg = 5.0;
  double remesh_trigger_fraction = 0.03;
  // Second auto trigger, narrow converging strips (feature_strips.h): remesh when, after cusp trimming and
  // curve dropping, a run of at least remesh_trigger_strip_rungs free edges (sharing triangles) joins two
  // curves that are no more than remesh_trigger_strip_gap mean curve-edge lengths apart and meet at
  // remesh_trigger_strip_angle_deg or more; 0 rungs disables. Longest run measured (session 7, gap 1.6,
  // angle 8.5): mambo_S1_evocube 5, M4 3, M5 3 (rsp fails / times out without remeshing); M9 2, S1 1,
  // S5 1, cheburashka 2, fandisk / M1 / M2 / M6 / M8 / S7-S9 / S22-S26 / S31 / B0 / organic meshes 0.
  int remesh_trigger_strip_rungs = 3;
  double remesh_trigger_strip_angle_deg = 8.5;
  double remesh_trigger_strip_gap = 1.6;
  // Third auto trigger, parallel curves one triangle apart (issue 8, MAMBO M8): remesh when the refinement
  // would split more free edges joining two curve vertices (midpoint splits), not counting those that end
  // at a feature corner, than this fraction of the constrained edges; 0 disables. The remesher then puts
  // vertices between the curves (M8: 310 -> 19 midpoint splits; rsp 11 its instead of a timeout).
  // Measured (session 9, default config; splits away from corners / constrained edges): M8 302 / 1110 =
  // 0.27, M9 0.32, cheburashka 0.07, mambo_B0_surface 0.06, fandisk 0.03, every other non-remeshed MAMBO
  // model <= 0.02, organic meshes 0 (no curves); spot without the noise filter 5 / 73, the 12-triangle cube 0.
  double remesh_trigger_split_fraction = 0.2;
  // ... and at least this many of those free edges end at a feature corner (the strips reach corners, where
  // the frames must turn across them: M8 8; M9, whose 200 splits lie between parallel curves away from
  // corners, 0: M9 converges unremeshed (69 + 31 its) but failed when remeshed at its density and needed
  // the pipeline retry, 14 its). 0: the fraction alone.
  int remesh_trigger_split_corners = 4;
  // Remesh target of the split trigger: at least this many triangles per input triangle (the input is
  // well shaped, so its density is the resolution the user gave; the default remesh_faces of 20000
  // coarsened M8 from 42400 to 23862 triangles, rsp then took 25 + 28 its). 0: remesh_faces alone.
  double remesh_split_min_face_ratio = 1.0;
  // Internal (not a config key): the sharp edges are these vertex pairs instead of the dihedral test
  // and the noise filter (the second pass after remeshing); cap flips are skipped then.
  bool use_given_sharp_edges = false;
  std::vector<std::array<int, 2>> given_sharp_edges;
  bool log_summary = true;  // internal: the passes of a remeshed detection log one summary together
};

struct FeaturesReport {
  int num_cap_flips = 0;          // edges flipped before detection (flip_obtuse_angle_deg)
  int num_sharp_edges = 0;        // detected by the dihedral angle (input mesh)
  int num_boundary_edges = 0;     // input mesh
  int num_user_edges = 0;         // distinct user edges (input mesh)
  int num_sharp_networks = 0;     // connected sets of sharp edges (before the noise filter)
  int num_networks_kept = 0;
  int num_networks_dropped_short = 0;  // shorter than min_feature_length (checked first)
  int num_networks_dropped_noisy = 0;  // band noisier than max_feature_noise
  int num_sharp_edges_kept = 0;        // sharp edges left after the noise filter
  int num_sharp_edges_dropped = 0;     // sharp edges of dropped networks
  int num_cusp_edges_dropped = 0; // sharp edges unflagged at cusp corners (cusp_angle_deg)
  int num_dropped_curves = 0;     // curves shorter than min_curve_length
  int num_dropped_edges = 0;      // edges of those curves
  int num_barycentre_splits = 0;  // triangles with 3 (or 2: refine_barycentre_min_apex_deg) constrained edges split at the barycentre
  int num_midpoint_splits = 0;    // free edges joining two constraint-curve vertices split
  int num_wedge_splits = 0;       // edges split so narrow sectors have >= 4 faces (feature_refine.h)
  int num_sliver_flips = 0;       // edges flipped after the splits (refine_flip_slivers)
  int num_constrained_edges = 0;  // output mesh
  int num_curves = 0;             // output mesh
  int num_feature_corners = 0;    // output mesh
  int num_input_vertices = 0, num_input_faces = 0;
  bool remeshed = false;           // features.remesh ran (feature_remesh.h)
  std::string remesh_trigger;      // why: "on", "slivers", "narrow_strips", "midpoint_splits"; "" when not remeshed
  int trigger_midpoint_splits = 0;  // midpoint splits the refinement of the input would make (split trigger; input mesh)
  int trigger_constrained_edges = 0;  // constrained edges of the input after cusp trimming (its denominator)
  int trigger_corner_strip_edges = 0;  // free edges joining two curve vertices, one a feature corner (input mesh)
  int strip_longest_run = 0;       // narrow converging strip rungs in the longest run (feature_strips.h; input mesh)
  int strip_converging_rungs = 0;  // all narrow converging rungs (input mesh)
  double sliver_fraction = 0.0;   // input faces with a corner below remesh_trigger_angle_deg (after cap flips)
  int num_remesh_faces = 0;       // faces after remeshing, before the refinement
  double remesh_max_distance = 0; // symmetric max distance input <-> remeshed, fraction of the bbox diagonal
  int remesh_vertices_off_curves = 0;  // constrained vertices not put back onto the input curves (a flip or a long move)
  int remesh_vertices_on_coarse_curves = 0;  // not put back: coarse input curve (remesh_putback_max_turn_deg)
  double remesh_seconds = 0.0;
  int num_output_vertices = 0, num_output_faces = 0;
  double seconds = 0.0;
};

// mesh: #V by 3 / #F by 3, manifold, one component (throws Error(bad_input_data) otherwise, or
// when a user edge is not an edge of the mesh). Original vertices keep their ids and positions;
// the triangles differ from the input's where cap edges were flipped (num_cap_flips).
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
