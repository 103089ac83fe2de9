#include "pipeline/quantize_adapter.h"

#include <cstdio>

#include "pipeline/config.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/frame_field_artifact.h"
#include "pipeline/integrate_artifact.h"
#include "pipeline/quantize_artifact.h"
#include "quantize/from_integrate.h"

namespace rsp::pipeline {
using quantize::QuantizeOptions;

const OptionTable<QuantizeOptions>& quantize_options_table() {
  static const auto table =
      OptionTable<QuantizeOptions>("quantize")
          .number("uv_scale", &QuantizeOptions::uv_scale,
                  "Explicit uv scale (quads per unit of the normalized uv); overrides the config target when > 0.",
                  Range::at_least(0.0))
          .integer<int>("max_scale_steps", &QuantizeOptions::max_scale_steps,
                        "Grow the scale by scale_growth at most this many times until the integer-grid map is valid.",
                        Range::between(0, 64))
          .number("scale_growth", &QuantizeOptions::scale_growth,
                  "Scale factor per growth step (default 2^(1/4): the quad count grows by sqrt(2) per step).",
                  Range::between(1.01, 4.0))
          .integer<int>("max_scale_steps_with_input_folds", &QuantizeOptions::max_scale_steps_with_input_folds,
                        "Growth steps allowed when the untangler leaves folds in the input map (larger scales do "
                        "not remove them); -1: max_scale_steps.",
                        Range::between(-1, 64))
          .boolean("untangle_angle_guard", &QuantizeOptions::untangle_angle_guard,
                   "Undo an untangler pass that moves a 2 pi winding between vertices (wrong cone angle sums).")
          .boolean("merge_coincident_cones", &QuantizeOptions::merge_coincident_cones,
                   "Merge two cones rounded onto one grid point when their indices sum to -1/4..+1/4.")
          .boolean("separate_adjacent_cones", &QuantizeOptions::separate_adjacent_cones,
                   "While rounding, keep edge-adjacent cones off the same grid point (neighbouring integer).")
          .integer<int>("cone_separation_retries", &QuantizeOptions::cone_separation_retries,
                        "Same-scale retries with one cone coordinate moved when adjacent cones still coincide.",
                        Range::between(0, 64))
          .integer<int>("cone_separation_rings", &QuantizeOptions::cone_separation_rings,
                        "separate_adjacent_cones also keeps cone pairs within this many faces (one chart) off one "
                        "grid point; 1: edge-adjacent pairs only.",
                        Range::between(1, 16))
          .boolean("cone_separation_tied", &QuantizeOptions::cone_separation_tied,
                   "separate_adjacent_cones: a cone pair also counts as on one grid point when the difference of "
                   "both coordinates is determined and zero while one coordinate is still open (cones sharing an "
                   "iso-value; S31 at 4k: 5670 -> 4206 quads).")
          .number("cone_offset_max_distance", &QuantizeOptions::cone_offset_max_distance,
                  "Same-scale retry after the plain rounding chain fails: cone pairs of one chart closer than this "
                  "(uv units at the scale, both coordinates; a spanning forest by distance) get their offsets "
                  "rounded before any cone coordinate and may not coincide (spot 1k: 2 scale steps -> 0; S9 4k: "
                  "2 -> 1); 0: off.",
                  Range::at_least(0.0))
          .boolean("accept_collinear_faces", &QuantizeOptions::accept_collinear_faces,
                   "Zero-area uv triangles with three distinct collinear corners do not invalidate the map (angle "
                   "sums still checked; extract handles them); coincident corners and flips always do.")
          .boolean("local_repair", &QuantizeOptions::local_repair,
                   "After rounding leaves non-positive faces, move the integer values (cone coordinates, feature "
                   "iso-values, cut translations) near them jointly by +-1 / +-2 at the same scale before the "
                   "untangler, stiffening and a scale step.")
          .integer<int>("local_repair_rings", &QuantizeOptions::local_repair_rings,
                        "local_repair moves the values constraining the vertices within this many rings of the bad "
                        "faces.",
                        Range::between(1, 16))
          .integer<int>("local_repair_max_moves", &QuantizeOptions::local_repair_max_moves,
                        "local_repair keeps at most this many moves per attempt.", Range::between(1, 10000))
          .integer<int>("local_repair_max_candidates", &QuantizeOptions::local_repair_max_candidates,
                        "local_repair tries this many candidate values per move (nearest to the bad faces first).",
                        Range::between(1, 10000))
          .boolean("parity_watch_translations", &QuantizeOptions::parity_watch_translations,
                   "Parity repair also re-checks the cut translations while cones, cut nodes and features are "
                   "rounded.")
          .boolean("parity_repair_translations", &QuantizeOptions::parity_repair_translations,
                   "Parity repair also while the cut translations are rounded (S5 and S8 at 4000 quads stopped on a "
                   "translation forced to a half integer by the ones rounded before it).")
          .boolean("retry_locked_cone_faces", &QuantizeOptions::retry_locked_cone_faces,
                   "A face left non-positive with all corners fixed by the integers and a cone corner (a cone "
                   "rounded onto a nearby feature line) joins the cone separation retries at the same scale.")
          .integer<int>("retry_near_cone_max_faces", &QuantizeOptions::retry_near_cone_max_faces,
                        "When at most this many faces stay non-positive, the cone coordinates near them whose "
                        "rounding was uncertain are retried on their other neighbouring integer at the same scale "
                        "(lion at 4000 quads); 0: off.",
                        Range::at_least(0))
          .integer<int>("retry_near_cone_rings", &QuantizeOptions::retry_near_cone_rings,
                        "Near-cone retry: cones on faces within this many edge-neighbour rings of the "
                        "non-positive faces.",
                        Range::between(0, 64))
          .number("retry_near_cone_min_residue", &QuantizeOptions::retry_near_cone_min_residue,
                  "Near-cone retry: only cone coordinates rounded by at least this much (uv units).",
                  Range::between(0.0, 0.5))
          .integer<int>("parity_first_retries", &QuantizeOptions::parity_first_retries,
                        "Same-scale retries after a parity conflict, each rounding the integers of the conflicts so "
                        "far before all others (M2 at 1000, S26 at 16000 quads); 0: off.",
                        Range::between(0, 64))
          .boolean("pin_cone_feature_offsets", &QuantizeOptions::pin_cone_feature_offsets,
                   "Retry of a failed scale: a cone off the features whose face's opposite edge is a feature line "
                   "closer than pin_cone_feature_max_distance is tied to that line's value +-1 on its side (M9 at "
                   "4000 quads: the cone was rounded onto the line).")
          .number("pin_cone_feature_max_distance", &QuantizeOptions::pin_cone_feature_max_distance,
                  "Pinned retry: largest cone-to-feature-line distance (uv units) that pins.",
                  Range::greater_than(0.0))
          .number("max_seconds", &QuantizeOptions::max_seconds,
                  "Time budget of the stage in process CPU seconds: no new attempt, batch or scale step starts "
                  "after it and the stage fails with a 'time budget exceeded' error; 0: no limit.",
                  Range::at_least(0.0))
          .number("max_seconds_per_scale", &QuantizeOptions::max_seconds_per_scale,
                  "CPU seconds per scale from its start: the plain attempt always completes; after them no further "
                  "same-scale retry or rounded batch of one starts and the next, larger scale is tried (a growth "
                  "step; stanford-bunny / armadillo 4k spent ~200 s per scale and timed out; S31 4k needs 50-65 s at its "
                  "first scale); 0: no limit.",
                  Range::at_least(0.0))
          .boolean("reuse_solver_ordering", &QuantizeOptions::reuse_solver_ordering,
                   "The linear solves of an attempt reuse the pivot order (nested dissection) of its first "
                   "factorization restricted to the variables still free, renewed when the fill grows by 5% "
                   "(bunny: solver CPU -18%); the same solutions up to round-off, which moves roundings (S8 "
                   "4k: 3929 -> 4015 quads; M2 1k without cone offsets: valid -> invalid), hence off by default; "
                   "false: a fresh ordering per solve.")
          .integer<int>("repair_untangle_max_ring", &QuantizeOptions::repair_untangle_max_ring,
                        "Untangler after rounding (integers fixed): local passes on the 2-, 4-, 8-rings of the "
                        "folds up to this ring (0: none).",
                        Range::between(0, 8))
          .boolean("repair_untangle_global", &QuantizeOptions::repair_untangle_global,
                   "Untangler after rounding: also a global pass (slow; it did not complete a repair in the "
                   "census runs).")
          .boolean("keep_feature_order", &QuantizeOptions::keep_feature_order,
                   "While rounding, cone and feature corners close to each other in one chart keep their order "
                   "and stay >= 1 apart (thin strips between parallel feature lines do not collapse).")
          .integer<int>("feature_order_rings", &QuantizeOptions::feature_order_rings,
                        "keep_feature_order applies to pairs within this many faces.", Range::between(1, 16))
          .number("multiple_rounding_threshold", &QuantizeOptions::multiple_rounding_threshold,
                  "Greedy rounding: round several integers together while their summed residue stays below this.",
                  Range::between(0.0, 1.0))
          .number("min_batch_fraction", &QuantizeOptions::min_batch_fraction,
                  "Greedy rounding: round at least this fraction of the open integers of a class per solve.",
                  Range::between(0.0, 1.0))
          .integer<int>("stiffening_iterations", &QuantizeOptions::stiffening_iterations,
                        "Re-solves with the integers fixed and the weights of non-positive faces raised.",
                        Range::between(0, 1000))
          .number("stiffening_factor", &QuantizeOptions::stiffening_factor,
                  "Weight multiplier per stiffening iteration.", Range::at_least(1.0))
          .boolean("round_cut_nodes", &QuantizeOptions::round_cut_nodes,
                   "Also put cut branch points on integer points.")
          .integer<int>("parity_guard_max_class", &QuantizeOptions::parity_guard_max_class,
                        "Parity-conflict guard for cones (0), cut nodes (1), features (2); -1 disables it (slow "
                        "above ~1k faces).",
                        Range::between(-1, 2))
          .integer<int>("parity_repair_max_class", &QuantizeOptions::parity_repair_max_class,
                        "Parity repair while rounding cones (0), cut nodes (1), features (2): when a rounded "
                        "value forces an open cone or feature coordinate off the integers, try the neighbouring "
                        "integers instead; -1 disables it.",
                        Range::between(-1, 2))
          .boolean("untangle_angle_check", &QuantizeOptions::untangle_angle_check,
                   "Discard an untangled rounded map that changes uv angle sums at vertices.")
          .number("integer_tolerance", &QuantizeOptions::integer_tolerance,
                  "Max distance to an integer accepted before snapping.", Range::open_closed(0.0, 0.5))
          .boolean("untangle", &QuantizeOptions::untangle,
                   "Untangle folded triangles (fold-over-free energy in the reduced seamless variables) before "
                   "rounding and, with the integers fixed, after it.");
  return table;
}

QuantizeOptions quantize_options_for(const Json& resolved, const Config& config, double transform_scale) {
  QuantizeOptions o = quantize_options_table().to_struct(resolved);
  if (config.target.kind == TargetSpec::Kind::faces) {
    o.target_faces = double(config.target.faces);
  } else {
    o.target_edge_length = config.target.edge_length * transform_scale;  // x_normalized = scale * x_user
  }
  return o;
}

namespace {

std::string describe_quantize(const Json& s) {
  if (!s.contains("expected_quads")) return "";
  char buf[384];
  std::snprintf(buf, sizeof buf,
                "%lld quads expected (target %.0f), scale %.4g after %d growth step(s), %d integer variables, "
                "%d rounding solves, flips %d -> %d (untangled input %d)",
                s.value("expected_quads", 0LL), s.value("target_quads", 0.0), s.value("final_scale", 0.0),
                s.value("scale_steps", 0), s.value("num_integer_variables", 0), s.value("num_rounding_solves", 0),
                s.value("flips_before", 0), s.value("flips_after", 0), s.value("flips_after_untangle", 0));
  return buf;
}

}  // namespace

void register_quantize_stage(StageRegistry& registry) {
  registry.add_codec(quantize_artifact_codec());
  StageDef s;
  s.name = "quantize";
  s.version = 8;  // 8: cone offset retry, time cap per scale, reused solver ordering; 7: cone separation of tied coordinates; 6: near-cone, parity-first and pinned retries; 2: angle guard, cone separation, feature order, 2^(1/4) steps; 3: collinear faces
                  // accepted, repair untangler without the global pass; 4: local repair of a rounding,
                  // parity watch of cut translations; 5: parity repair of cut translations, retries of
                  // cone-locked faces, CPU time budget
  s.options = &quantize_options_table();
  s.inputs = {"features", "frame_field", "integrate"};
  s.output = kQuantizeArtifactType;
  s.doc = "Integer-grid map at the target quad size: greedy rounding of cones, features and cut transitions "
          "with re-solves, growing the scale until the map is valid (QUANTIZE_EXTRACT 3.5, 6.3).";
  s.external_key = [](const Config& config) { return Json{{"target", config.target.to_json()}}; };
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    const auto& fma = artifact_value<FeatureMeshArtifact>(ctx.inputs.at(0), "features");
    const auto& field = artifact_value<FrameFieldArtifact>(ctx.inputs.at(1), "frame_field").field;
    const auto& integ = artifact_value<IntegrateArtifact>(ctx.inputs.at(2), "integrate");
    const QuantizeOptions options = quantize_options_for(ctx.options, ctx.config, fma.transform.scale);
    const quantize::SeamlessMap map =
        quantize::seamless_map_from_integrate(fma.features.mesh, integ.param, fma.features.edge_constrained, field);
    quantize::QuantizeResult r = quantize::quantize_seamless_map(map, options);
    QuantizeArtifact out;
    out.igm = std::move(r.igm);
    out.transform = fma.transform;
    out.report = quantize_report_json(r.report, r.validity);
    ctx.summary = out.report;
    ctx.summary.erase("attempts");
    ctx.summary["num_attempts"] = r.report.attempts.size();
    ctx.summary["valid"] = r.validity.valid;
    ctx.summary["report_file"] = kQuantizeReportFile;
    return make_artifact(std::move(out));
  };
  s.describe = describe_quantize;
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
