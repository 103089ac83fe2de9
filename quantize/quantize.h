// Stage `quantize`: seamless map -> integer-grid map at the requested quad size
// (design/QUANTIZE_EXTRACT.md 3.1, 6.3; issue 5).
#pragma once
#include <string>
#include <vector>

#include "quantize/igm_validity.h"
#include "quantize/integer_grid_map.h"
#include "quantize/seamless_map.h"
#include "quantize/untangle.h"

namespace rsp::quantize {

struct QuantizeOptions {
  double target_faces = 0.0;        // approximate quad count (used when > 0)
  double target_edge_length = 0.0;  // quad edge length in SeamlessMap::mesh units (used when > 0
                                    // and target_faces is 0)
  double uv_scale = 0.0;            // explicit uv scale; overrides both targets when > 0
  int max_scale_steps = 8;          // grow the scale by scale_growth at most this many times
  double scale_growth = 1.189207115002721;  // 2^(1/4): quads x sqrt(2) per step (was sqrt(2): x2)
  int max_scale_steps_with_input_folds = 2;  // cap when the pre-rounding untangler leaves folds (the
                                             // rounding rarely removes them); -1: no cap
  double multiple_rounding_threshold = 0.5;  // greedy: round together while the summed residue
                                             // stays below this (CoMISo's default, 3.1)
  double min_batch_fraction = 0.1;  // greedy: round at least this fraction of the open integers of
                                    // the current class per solve (fewer re-solves on big inputs)
  int stiffening_iterations = 8;    // MIQ stiffening (3.1): re-solve with the integers fixed and the
                                    // weights of non-positive faces and their neighbours raised
  double stiffening_factor = 4.0;   // weight multiplier per stiffening iteration
  bool round_cut_nodes = false;     // also put cut branch points on integer points (more constrained,
                                    // avoids parity conflicts without the guard; off by default)
  int parity_guard_max_class = -1;  // check rounding of cones (0), cut nodes (1), features (2) for
                                    // parity conflicts (reducer copy per candidate: O(#integers) each,
                                    // too slow above ~1k faces); -1 disables the guard
  int parity_repair_max_class = 2;  // rounding cones (0), cut nodes (1), features (2): after each
                                    // rounded value, re-check the open integers of these classes; if one
                                    // is forced off the integers (a half-integer holonomy fixed point
                                    // c = (I-R)^-1 t, 2.5 / 6.3) undo from a per-batch snapshot and try the
                                    // neighbouring integers (a copy per conflict, not per candidate); -1 off
  bool parity_repair_translations = true;  // parity repair also while rounding the cut translations
                                           // (class 3; S5 4k stopped on a translation forced to 12.5 by
                                           // the translations rounded before it)
  bool parity_watch_translations = true;  // parity repair: also re-check the cut translations (class 3)
                                          // while rounding cones / cut nodes / features (S26 4k: a feature
                                          // value forced a translation to -48.5 -> a scale step)
  bool untangle_angle_guard = true;  // untangler passes may not move a 2 pi winding between vertices
                                     // (fold-free vertices with a wrong angle sum; angle_sums.h)
  bool untangle_angle_check = true;  // discard an untangled rounded map that changes uv angle sums
  bool merge_coincident_cones = true;  // collapse an edge between two cones rounded onto one grid
                                       // point when their indices add up to -1/4..+1/4 (cone_merge.h)
  bool separate_adjacent_cones = true;  // while rounding cones (with the parity repair): a value that
                                       // puts two edge-adjacent cones onto one grid point is replaced
                                       // by its neighbouring integers (IGM singularity separation, 3.2)
  bool retry_locked_cone_faces = true;  // a face left non-positive whose corners the integers all fix and
                                        // that has a cone corner (S26 / M6 4k: a -1/4 cone 0.4-0.6 off a
                                        // feature line rounded onto it) joins the cone separation retries:
                                        // one coordinate of the cone on its other neighbouring integer
  int retry_near_cone_max_faces = 6;  // when at most this many faces stay non-positive, the cone coordinates
                                      // within retry_near_cone_rings of them rounded with a residue >=
                                      // retry_near_cone_min_residue join the same-scale retries (their
                                      // other neighbouring integer; M6 / S9 4k); 0: off
  int retry_near_cone_rings = 3;  // ... cones on faces within this many edge-neighbour rings of them (M6:
                                  // the cones 2-3 rings from two flipped faces at a feature line)
  double retry_near_cone_min_residue = 0.2;  // ... (lion 4k: a -1/4 cone rounded 0.2-0.3 onto two free points)
  int parity_first_retries = 3;  // same-scale retries after a parity conflict, each with the integers of
                                 // the conflicts so far rounded before every class (backtracking over
                                 // batches; M2 1k, S26 16k); 0: off
  bool pin_cone_feature_offsets = true;  // retry of a failed scale: a cone (not on a feature) whose face's opposite
                                         // edge is a feature edge less than pin_cone_feature_max_distance
                                         // units away gets its coordinate across the line tied to the
                                         // line's value +-1 (M6 / S9 / M9 4k: the cone was rounded onto it)
  double pin_cone_feature_max_distance = 1.0;
  bool keep_feature_order = true;  // while rounding cones / cut nodes / features (with the parity repair):
                                   // cone / feature corners near each other (feature_order_rings, one
                                   // chart, < 2.5 units apart) keep their continuous order once fixed,
                                   // >= 1 apart (no collapsed or flipped strips between feature lines)
  int feature_order_rings = 2;     // keep_feature_order: pairs within this many faces (same chart)
  int cone_separation_rings = 1;    // separate_adjacent_cones also for cone pairs within this many faces
                                    // in one chart (1: edge-adjacent pairs only, the old rule)
  bool cone_separation_tied = true;  // separate_adjacent_cones: a pair counts as collapsed when the difference of
                                     // both coordinates is determined and zero, not only when all four are fixed
                                     // (stanford-bunny 4k: two adjacent boundary cones share the loop's iso-value)
  double cone_offset_max_distance = 2.0;  // same-scale retry after the plain chain fails: cone pairs in one
                                          // chart closer than this (uv units at the scale, both coordinates)
                                          // get their offsets rounded before any cone coordinate and may not
                                          // coincide (cone_offsets.h; spot 1k: two cones rounded apart by a
                                          // unit each swapped windings, 2 scale steps); 0: off
  bool cone_offset_retry_near_folds = false;  // the cone offset retry runs only when a face the plain chain left
                                              // non-positive lies within 2 rings of a cone of a close pair (or the
                                              // chain left wrong angle sums or no map): a failure elsewhere is not
                                              // what rounding the offsets first changes
  int cone_separation_retries = 2;  // same-scale retries when adjacent cones round onto one grid point
                                    // (the second-nearest integer for one coordinate of one of them)
  bool accept_collinear_faces = true;  // zero-area uv faces with three distinct collinear corners and no
                                       // cone corner do not invalidate the IGM (angle sums still checked;
                                       // extract handles them exactly); coincident corners always do
  bool local_repair = true;         // after rounding, move the integer rows (cones, feature iso-values,
                                    // cut translations) constraining the vertices near non-positive
                                    // faces jointly by +-1 / +-2 at the same scale (local_repair.h)
                                    // before the untangler, stiffening and a scale step
  int local_repair_rings = 3;       // ... rows of the vertices within this many rings of the bad faces
  int local_repair_max_moves = 40;  // ... at most this many moves per attempt
  int local_repair_max_candidates = 48;  // ... candidate rows per move (nearest first)
  int repair_untangle_max_ring = 4;  // untangler after rounding (integers fixed): local passes on the
                                     // 2-, 4-, 8-rings of the folds up to this ring (0: none)
  bool repair_untangle_global = false;  // ... and a global pass (was always run; it never completed a
                                        // repair in the census logs, and is the slow part of a failure)
  double max_seconds = 600.0;       // time budget of the stage in process CPU seconds (std::clock, so
                                    // load-independent): no new attempt, batch or scale step starts after
                                    // it; the stage then fails with "time budget ... exceeded" (armadillo
                                    // ran into the 400 s batch limit in quantize; S5 at 1000 quads needs
                                    // ~150-250 s CPU, so 180 made it fail); 0: none
  bool reuse_solver_ordering = false;  // the linear solves of an attempt reuse the pivot order of its first
                                       // factorization (nested dissection), restricted to the variables still
                                       // free, renewed when its fill grows (reduced_solve.h; the same solutions
                                       // up to round-off); false: a fresh ordering per solve (session 8). Off by
                                       // default: the round-off moves roundings (M2 1k without the cone offset
                                       // retry: valid -> invalid; S8 4k 3929 -> 4015) for -11% quantize CPU
  double max_seconds_per_scale = 120.0;  // CPU seconds per scale, from its start: the plain attempt always
                                        // completes; after them no further same-scale retry (or rounded batch
                                        // of one) starts and the next, larger scale is tried (a growth step;
                                        // the attempt's outcome says so; stanford-bunny / armadillo 4k:
                                        // ~200 s CPU per scale without it). Not 60: S31 4k needs 50-65 s CPU
                                        // at its first scale (load-dependent) and grew twice at 60; 0: none
  int retry_max_fold_clusters = -1;  // the same-scale retries (local repair, cone separation, the cone offset
                                     // and pinned chains) run only when the plain attempt of a scale leaves
                                     // at most this many clusters of non-positive faces (faces sharing a
                                     // vertex are one cluster); more: the next scale at once (organic meshes
                                     // at 4k: dozens of clusters that no retry repaired); -1: always retry
  double integer_tolerance = 1e-6;  // max distance to an integer accepted before snapping
  bool untangle = true;             // untangle the input map (seamless + aligned kept exact) before
                                    // rounding and the rounded map (integers fixed) after it (6.4, 7)
};

struct QuantizeAttempt {
  double scale = 0.0;
  bool valid = false;
  std::string outcome;              // "valid", or why the attempt failed
  int num_non_positive_faces = -1;  // after rounding and stiffening (-1: not reached)
  int num_non_positive_before_stiffening = -1;  // right after rounding (before any repair)
  int num_non_positive_after_untangle = -1;     // after the untangler with the integers fixed
  int num_stuck_faces = 0;                      // non-positive faces whose vertices are all fixed
  int num_non_positive_before_local_repair = -1;  // right after rounding, when the local repair ran
  int num_local_repair_moves = 0;               // integer row moves kept by the local repair
  int num_first_non_positive = -1;    // non-positive faces left by the scale's first (plain) attempt (-1: no map)
  int num_first_clusters = -1;        // ... in this many vertex-connected clusters (retry_max_fold_clusters)
  double cpu_seconds = 0.0;           // process CPU of the scale
  long long expected_quads = 0;
};

struct QuantizeReport {
  std::string method = "greedy_rounding";
  double target_quads = 0.0;        // quad count the initial scale aims at
  double initial_scale = 0.0;
  double final_scale = 0.0;
  int scale_steps = 0;              // scale_growth steps used
  long long expected_quads = 0;     // sum of uv areas of the result
  int num_cones = 0;
  int num_cut_edges = 0;
  int num_integer_variables = 0;    // cone coordinates + feature iso-values + cut translations
  int num_rounding_solves = 0;      // linear solves in the final attempt
  int num_stiffening_iterations = 0; // in the final attempt
  int num_merged_cones = 0;         // coincident cone pairs collapsed in the final attempt
  int num_cone_offset_pairs = 0;    // close cone pairs whose offsets the final attempt rounded first
                                    // (the cone offset retry, cone_offset_max_distance; 0: not used)
  int num_local_repair_moves = 0;   // integer row moves of the local repair in the final attempt
  int flips_before = 0;             // non-positive input triangles (exact)
  int flips_after_untangle = 0;     // non-positive after the pre-rounding untangler (exact)
  int bad_angle_sums_before = 0;    // vertices whose uv angle sum differs from the cone index (input)
  int bad_angle_sums_away_from_folds = 0;  // of which none of the incident faces is folded (input)
  int bad_angle_sums_after_untangle = 0;   // after the pre-rounding untangler
  int infeasible_feature_vertices = 0;     // vertices whose feature sectors cannot all be fold-free
                                           // under the alignment constraints (feature_sectors.h)
  std::string untangle_summary;     // what the pre-rounding untangler did
  double untangle_seconds = 0.0;
  int flips_after = 0;              // non-positive faces of the result other than accepted collinear ones
  int num_collinear_faces = 0;      // zero-area faces with distinct collinear corners in the result
  double input_seam_residual = 0.0;
  double seconds = 0.0;
  std::vector<QuantizeAttempt> attempts;
};

struct QuantizeResult {
  IntegerGridMap igm;
  QuantizeReport report;
  IgmValidity validity;
};

// uv scale for the target: sqrt(target_quads / uv area), target_quads = target_faces or
// mesh area / target_edge_length^2. Throws Error(bad_config) when no target is set.
double uv_scale_for_target(const SeamlessMap& map, const QuantizeOptions& options, double* target_quads = nullptr);

// Untangles the map in place in the reduced seamless + aligned variables (the pre-rounding step of
// quantize_seamless_map): corner_uv / edge_rotation are rewritten in charts glued along a spanning tree.
UntangleReport untangle_seamless_map(SeamlessMap& map, bool angle_guard = true);

// Greedy MIQ-style rounding with re-solves, growing the scale until the IGM is valid. Throws
// Error(stage_failed) when no attempt gives a valid map (the message lists the attempts).
QuantizeResult quantize_seamless_map(const SeamlessMap& map, const QuantizeOptions& options);

}  // namespace rsp::quantize
