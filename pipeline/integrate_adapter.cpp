#include "pipeline/integrate_adapter.h"

#include <cstdio>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/log.h"
#include "pipeline/config.h"
#include "pipeline/cut_artifact.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/frame_field_artifact.h"
#include "pipeline/integrate_artifact.h"
#include "pipeline/rsp_artifact.h"
#include "stages/integrate/param_report.h"

namespace rsp::pipeline {
using O = IntegrateStageOptions;

stages::IntegrateOptions IntegrateStageOptions::to_integrate_options() const {
  stages::IntegrateOptions o;
  o.align_constrained = align_constrained;
  o.min_edge_weight = min_edge_weight;
  o.reject_forced_degenerate = reject_forced_degenerate;
  o.fill_limit = core::FillLimit{fill_max_terms, fill_max_fill};
  o.retry_fill_limit = core::FillLimit{retry_fill_max_terms, retry_fill_max_fill};
  o.schur_max_rows = schur_max_rows;
  o.flip_reweight_rounds = flip_reweight_rounds;
  o.flip_reweight_factor = flip_reweight_factor;
  o.flip_reweight_min_weight = flip_reweight_min_weight;
  o.flip_reweight_rings = flip_reweight_rings;
  return o;
}

const OptionTable<IntegrateStageOptions>& integrate_options_table() {
  static const auto table =
      OptionTable<O>("integrate")
          .boolean("align_constrained", &O::align_constrained,
                   "Hard alignment of feature and boundary edges to a u or v iso-line.")
          .number("min_edge_weight", &O::min_edge_weight,
                  "Cotan edge weights below this are clamped to it (RSP_MATH pitfall 8).")
          .boolean("reject_forced_degenerate", &O::reject_forced_degenerate,
                   "Fail when the alignment constraints force a triangle to zero area.")
          .integer<int>("fill_max_terms", &O::fill_max_terms,
                        "Elimination: max terms of one eliminated variable's expression (first pass).",
                        Range::at_least(1))
          .integer<long>("fill_max_fill", &O::fill_max_fill,
                         "Elimination: max fill added by one row (first pass).", Range::at_least(1))
          .integer<int>("retry_fill_max_terms", &O::retry_fill_max_terms,
                        "Elimination retry: max terms; rows over the retry limits are solved as constraints.",
                        Range::at_least(1))
          .integer<long>("retry_fill_max_fill", &O::retry_fill_max_fill, "Elimination retry: max fill of one row.",
                         Range::at_least(1))
          .integer<int>("schur_max_rows", &O::schur_max_rows,
                        "More deferred constraint rows than this: KKT (LU) instead of the Schur complement.",
                        Range::at_least(0))
          .integer<int>("flip_reweight_rounds", &O::flip_reweight_rounds,
                        "Folded triangles after the least-squares solve: up to this many re-solves with the faces "
                        "around each fold weighted up (0 = off).",
                        Range::at_least(0))
          .number("flip_reweight_factor", &O::flip_reweight_factor,
                  "Flip reweighting: weight factor per round on the faces around a fold.", Range::at_least(1.0))
          .number("flip_reweight_min_weight", &O::flip_reweight_min_weight,
                  "Flip reweighting: edge weight floor on those faces (controls obtuse slivers, whose long edge has "
                  "a negative cotan weight).",
                  Range::at_least(0.0))
          .integer<int>("flip_reweight_rings", &O::flip_reweight_rings,
                        "Flip reweighting: rings of faces (sharing a vertex) around each fold.", Range::at_least(0))
          .boolean("write_debug_obj", &O::write_debug_obj,
                   "Also store parameterization.obj (v in user units, vt per corner, f v/vt, constrained edges "
                   "as l lines) in the cache entry; its path is printed.");
  return table;
}

namespace {

std::string describe_integrate(const Json& s) {
  if (!s.contains("flipped_triangles")) return "";
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%d flipped, %d degenerate; non-orthogonality mean %.3g / l2 %.3g / max %.3g deg; seam residual "
                "%.1e, alignment residual %.1e; %d seam + %d alignment rows, %d deferred",
                s.value("flipped_triangles", 0), s.value("degenerate_triangles", 0),
                s.value("nonorthogonality_mean_deg", 0.0), s.value("nonorthogonality_l2_deg", 0.0),
                s.value("nonorthogonality_max_deg", 0.0), s.value("seam_residual", 0.0),
                s.value("alignment_residual", 0.0), s.value("num_seam_rows", 0), s.value("num_alignment_rows", 0),
                s.value("num_deferred_rows", 0));
  return buf;
}

}  // namespace

void register_integrate_stage(StageRegistry& registry) {
  registry.add_codec(integrate_artifact_codec());
  StageDef s;
  s.name = "integrate";
  s.version = 2;  // 2: flip reweighting
  s.options = &integrate_options_table();
  s.inputs = {"features", "frame_field", "rsp", "cut"};
  s.output = kIntegrateArtifactType;
  s.doc = "Seamless per-corner uv from (u, v, theta) by a Poisson solve on the cut mesh, exactly seamless across "
          "the cut and aligned on features (RSP_MATH 6.1, 6.3).";
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    const IntegrateStageOptions options = integrate_options_table().to_struct(ctx.options);
    const auto& fma = artifact_value<FeatureMeshArtifact>(ctx.inputs.at(0), "features");
    const auto& field = artifact_value<FrameFieldArtifact>(ctx.inputs.at(1), "frame_field").field;
    const auto& sol = artifact_value<RspArtifact>(ctx.inputs.at(2), "rsp").solution;
    const auto& cut = artifact_value<CutArtifact>(ctx.inputs.at(3), "cut").cut;
    const stages::FeatureMesh& fm = fma.features;
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
    IntegrateArtifact out;
    out.param = stages::integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v,
                                                   sol.theta, options.to_integrate_options());
    const stages::ParamReport q = stages::compute_param_report(topo, geom, field, out.param, sol.u, sol.v, sol.theta);
    out.report = param_report_json(q);
    const stages::Parameterization& p = out.param;
    ctx.summary = out.report;
    ctx.summary["translation_residual"] = p.translation_residual;
    ctx.summary["num_seam_rows"] = p.num_seam_rows;
    ctx.summary["num_alignment_rows"] = p.num_alignment_rows;
    ctx.summary["num_redundant_rows"] = p.num_redundant_rows;
    ctx.summary["num_free_variables"] = p.num_free_variables;
    ctx.summary["num_deferred_rows"] = p.num_deferred_rows;
    ctx.summary["num_refinement_steps"] = p.num_refinement_steps;
    ctx.summary["num_clamped_weights"] = p.num_clamped_weights;
    ctx.summary["flips_before_reweighting"] = p.flips_before_reweighting;
    ctx.summary["flip_reweight_rounds"] = p.flip_reweight_rounds;
    ctx.summary["reduced_nonzeros"] = p.reduced_nonzeros;
    ctx.summary["report_file"] = kParamReportFile;
    if (options.write_debug_obj) {
      if (ctx.config.cache.enabled) {
        out.debug_mesh = std::make_shared<const stages::FeatureMesh>(feature_mesh_in_user_units(fma));
        ctx.summary["debug_obj"] = kIntegrateDebugObj;
      } else {
        core::log_warn("integrate: write_debug_obj needs the cache (the OBJ goes into the cache entry); not written");
      }
    }
    return make_artifact(std::move(out));
  };
  s.describe = describe_integrate;
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
