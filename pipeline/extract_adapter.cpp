#include "pipeline/extract_adapter.h"

#include <cstdio>
#include <filesystem>

#include "pipeline/config.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/goals.h"
#include "pipeline/mesh_artifact.h"
#include "pipeline/quantize_artifact.h"

namespace rsp::pipeline {
using extract::ExtractOptions;
using extract::MetricsOptions;
using extract::SmoothOptions;
using O = ExtractStageOptions;

const OptionTable<ExtractStageOptions>& extract_options_table() {
  static const auto table =
      OptionTable<O>("extract")
          .boolean("allow_folds", &ExtractOptions::allow_folds,
                   "Trace through negatively oriented uv triangles when no grid point lies in a fold (QEx); false: "
                   "any negative triangle fails the stage.")
          .boolean("repair_folds", &ExtractOptions::repair_folds,
                   "With allow_folds: when the fold-tolerant extraction fails (a fold covers a grid point), "
                   "re-triangulate each fold region in uv (exact ear clipping, one chart, no cone or feature "
                   "inside) so the grid points it duplicated merge, and extract again.")
          .integer<int>("fold_repair_rings", &ExtractOptions::fold_repair_rings,
                        "Rings a fold region may grow by while looking for a repairable disk.",
                        Range::between(1, 64))
          .number("transition_tolerance", &ExtractOptions::transition_tolerance,
                  "Max mismatch of the uvs across an edge under its integer transition (uv units).",
                  Range::greater_than(0.0))
          .number("snap_tolerance", &ExtractOptions::snap_tolerance,
                  "Feature/boundary iso-coordinates within this of an integer are snapped (uv units).",
                  Range::at_least(0.0))
          .integer<int>("max_trace_steps", &ExtractOptions::max_trace_steps,
                        "Triangles one grid edge may cross before the trace gives up.", Range::at_least(1))
          .boolean("require_uv_area_match", &ExtractOptions::require_uv_area_match,
                   "Fail unless the quad count equals the summed uv area of the integer-grid map.")
          .boolean("fix_inverted_quads", &ExtractOptions::fix_inverted_quads,
                   "Move the vertices of inverted quads (scaled Jacobian < 0, e.g. next to cones where the map is "
                   "strongly non-uniform) on the surface / their feature curve until the quads are convex; cones and "
                   "feature corners stay. Connectivity is unchanged.")
          .number("fix_inverted_target", &ExtractOptions::fix_inverted_target,
                  "fix_inverted_quads: scaled Jacobian the moved vertices' quads are pushed towards.",
                  Range::between(0.0, 1.0))
          .boolean("relax_collapsed_quads", &ExtractOptions::relax_collapsed_quads,
                   "With fix_inverted_quads: quads still below relax_collapsed_threshold afterwards (cells the map "
                   "collapsed at cones) are opened by relaxing all movable vertices within a few rings together on "
                   "the surface (feature vertices on their curves); kept only if it improves the worst quads.")
          .number("relax_collapsed_threshold", &ExtractOptions::relax_collapsed_threshold,
                  "relax_collapsed_quads: scaled Jacobian below which a quad seeds the relaxation.",
                  Range::between(0.0, 1.0))
          .boolean("dissolve_folded_cone_cells", &ExtractOptions::dissolve_folded_cone_cells,
                   "A +3/4 cone (valence 1) has one grid cell folded onto itself, which no pure quad mesh can hold: "
                   "remove that cell and let its glued corner take the cone's place (QEx-style face split); the quad "
                   "count is then the uv area minus the removed cells. false: such a cell fails the stage.")
          .path("failure_output_prefix", &ExtractOptions::failure_output_prefix,
                "If set and the stage fails: write <prefix>_partial.obj and <prefix>_report.txt; \"\" for none.")
          .boolean("write_partial", &O::write_partial,
                   "On failure write the partial mesh and the report beside the output (<output stem>_partial.obj, "
                   "<output stem>_report.txt) unless failure_output_prefix is set.")
          .integer<int>("smooth_iterations", &SmoothOptions::iterations,
                        "Gauss-Seidel sweeps of surface-constrained Laplacian smoothing (vertices stay on the input "
                        "surface, feature vertices on their curves, cones and corners fixed); 0 = off, as in the paper.",
                        Range::at_least(0))
          .number("smooth_step", &SmoothOptions::step, "Smoothing: relaxation factor toward the neighbour average.",
                  Range::open_closed(0.0, 1.0))
          .number("smooth_min_scaled_jacobian", &SmoothOptions::min_scaled_jacobian,
                  "Smoothing: a move may not push an incident quad's scaled Jacobian below this (or below its old "
                  "value if that is lower).",
                  Range::at_least(-1.0))
          .number("histogram_bin_degrees", &MetricsOptions::histogram_bin_degrees,
                  "Metrics: bin width of the corner-angle-deviation histogram (0..90 degrees).",
                  Range::open_closed(0.0, 90.0))
          .number("sample_spacing", &MetricsOptions::sample_spacing,
                  "Metrics: surface sample spacing for the distances, fraction of the bounding-box diagonal.",
                  Range::greater_than(0.0))
          .integer<int>("max_samples_per_triangle", &MetricsOptions::max_samples_per_triangle,
                        "Metrics: cap of distance samples per triangle.", Range::at_least(1))
          .integer<long long>("max_distance_samples", &MetricsOptions::max_distance_samples,
                              "Metrics: distance samples per direction; the spacing widens to stay below.",
                              Range::at_least(1))
          .number("feature_tolerance", &MetricsOptions::feature_tolerance,
                  "Metrics: an input feature point is covered within this fraction of the diagonal of a quad edge.",
                  Range::greater_than(0.0));
  return table;
}

namespace {

std::string describe_extract(const Json& s) {
  if (!s.contains("quads")) return "";
  const Json& m = s.value("metrics", Json::object());
  const Json& a = m.value("angle_deviation_deg", Json::object());
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%d quads (target %d), quad fraction %.3g, %d+%d irregular vertices, corner angle deviation median "
                "%.2f / mean %.2f / p95 %.2f / max %.2f deg, scaled Jacobian min %.3f, Hausdorff %.2e, chi %d -> %d",
                s.value("quads", 0), m.value("target_faces", 0), m.value("quad_fraction", 0.0),
                m.value("interior_irregular", 0), m.value("boundary_irregular", 0), a.value("median", 0.0),
                a.value("mean", 0.0), a.value("p95", 0.0), a.value("max", 0.0), m.value("scaled_jacobian_min", 0.0),
                m.value("hausdorff", 0.0), m.value("euler_input", 0), m.value("euler_output", 0));
  std::string out = buf;
  if (m.contains("unsmoothed")) {
    const Json& u = m["unsmoothed"];
    const Json& ua = u.value("angle_deviation_deg", Json::object());
    std::snprintf(buf, sizeof buf, "; unsmoothed: deviation median %.2f / mean %.2f / max %.2f deg, Hausdorff %.2e",
                  ua.value("median", 0.0), ua.value("mean", 0.0), ua.value("max", 0.0), u.value("hausdorff", 0.0));
    out += buf;
  }
  return out;
}

// The user's triangles (the `load` mesh) in user units.
core::Mesh original_in_user_units(const MeshArtifact& load) {
  core::Mesh m = load.mesh;
  for (int i = 0; i < m.num_vertices(); ++i) {
    const core::Vec3 x = m.vertices.row(i).transpose();
    m.vertices.row(i) = load.transform.to_user(x).transpose();
  }
  return m;
}

// A remeshed input (features.remesh): the distances, Euler characteristic and boundary loops are
// measured against the user's original triangles; the values against the remeshed surface the map
// lives on move to "remeshed_surface". Feature coverage stays against the remeshed surface's curves
// (the kept creases; the original's raw 40-degree edges include the sliver noise).
Json against_original_input(Json metrics, const extract::QuadMesh& quads, const core::Mesh& original,
                            const MetricsOptions& mo) {
  const extract::QuadMetrics o = extract::compute_quad_metrics(quads, original, {}, mo);
  Json remeshed = Json::object();
  const char* keys[] = {"hausdorff",     "hausdorff_quad_to_input", "hausdorff_input_to_quad",
                        "mean_distance", "vertex_distance_max",     "bbox_diagonal",
                        "euler_input",   "boundary_loops_input"};
  for (const char* k : keys) remeshed[k] = metrics[k];
  metrics["remeshed_surface"] = remeshed;
  metrics["hausdorff"] = o.hausdorff;
  metrics["hausdorff_quad_to_input"] = o.hausdorff_quad_to_input;
  metrics["hausdorff_input_to_quad"] = o.hausdorff_input_to_quad;
  metrics["mean_distance"] = o.mean_distance;
  metrics["vertex_distance_max"] = o.vertex_distance_max;
  metrics["bbox_diagonal"] = o.bbox_diagonal;
  metrics["euler_input"] = o.euler_input;
  metrics["boundary_loops_input"] = o.boundary_loops_input;
  metrics["distances_against"] = "original input (remeshed by features.remesh)";
  return metrics;
}

}  // namespace

void register_extract_stage(StageRegistry& registry) {
  registry.add_codec(extract_artifact_codec());
  StageDef s;
  s.name = "extract";
  s.version = 8;  // 8: relaxation of quads below SJ 0.174 in groups, off-curve feature vertices free; 7: a remeshed input's distances against the original triangles; 6: collapsed quads relaxed, folded cone cells dissolved; 5: inverted quads repaired;
                  // 4: fold repair, degenerate uv triangles, unbounded face walks
  s.options = &extract_options_table();
  s.inputs = {"features", "quantize", "load"};
  s.output = kExtractArtifactType;
  s.doc = "QEx-style extraction of the pure quad mesh from the integer-grid map, topology checks and quality "
          "metrics (QUANTIZE_EXTRACT 2, 6.5-6.7, 8).";
  // The metrics compare the quad count with the target.
  s.external_key = [](const Config& config) { return Json{{"target", config.target.to_json()}}; };
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    const ExtractStageOptions options = extract_options_table().to_struct(ctx.options);
    const auto& fma = artifact_value<FeatureMeshArtifact>(ctx.inputs.at(0), "features");
    const auto& qa = artifact_value<QuantizeArtifact>(ctx.inputs.at(1), "quantize");
    // Extract in the user's units (uv is unchanged by the similarity transform).
    quantize::IntegerGridMap igm = qa.igm;
    for (int i = 0; i < igm.mesh.num_vertices(); ++i) {
      const core::Vec3 x = igm.mesh.vertices.row(i).transpose();
      igm.mesh.vertices.row(i) = qa.transform.to_user(x).transpose();
    }
    ExtractOptions eo = options;
    if (options.write_partial && eo.failure_output_prefix.empty() && !ctx.config.output.empty()) {
      const std::filesystem::path p(ctx.config.output);
      eo.failure_output_prefix = (p.parent_path() / p.stem()).string();
    }
    extract::ExtractResult r = extract::extract_quad_mesh(igm, eo);
    const stages::FeatureMesh input = feature_mesh_in_user_units(fma);
    MetricsOptions mo = options;
    mo.target_faces = int(derive_goals(ctx.config.target, core::surface_area(input.mesh)).faces);
    const bool remeshed = fma.features.num_input_vertices == 0 && fma.features.mesh.num_vertices() > 0;
    const core::Mesh original =
        remeshed ? original_in_user_units(artifact_value<MeshArtifact>(ctx.inputs.at(2), "load")) : core::Mesh{};
    const auto metrics_of = [&](const extract::QuadMesh& quads) {
      Json m = quad_metrics_json(extract::compute_quad_metrics(quads, input.mesh, input.edge_constrained, mo));
      return remeshed ? against_original_input(std::move(m), quads, original, mo) : m;
    };
    Json metrics_json, smooth_json = {{"iterations", 0}};
    if (options.iterations > 0) {
      const Json unsmoothed = metrics_of(r.mesh);
      // Held: feature corners and cones (+ boundary corners: index != 0) of the mesh the map lives on.
      std::vector<int> fixed = input.feature_corners;
      if (input.mesh.num_vertices() == igm.mesh.num_vertices())
        for (int v = 0; v < igm.mesh.num_vertices(); ++v)
          if (igm.vertex_index_quarters[v] != 0) fixed.push_back(v);
      const extract::SmoothReport sr =
          extract::smooth_quad_mesh(r.mesh, input.mesh, input.edge_constrained, fixed, options);
      smooth_json = smooth_report_json(sr, options);
      metrics_json = metrics_of(r.mesh);
      metrics_json["unsmoothed"] = unsmoothed;
    } else {
      metrics_json = metrics_of(r.mesh);
    }
    metrics_json["smoothing"] = smooth_json;
    const extract::ExtractReport& e = r.report;
    ExtractArtifact out;
    out.mesh = std::move(r.mesh);
    out.metrics = metrics_json;
    out.report_text = e.summary();
    ctx.summary = {{"quads", e.num_quads},
                   {"vertices", out.mesh.num_vertices()},
                   {"feature_edges", int(out.mesh.feature_edges.size())},
                   {"uv_area", e.uv_area},
                   {"faces_positive", e.num_faces_positive},
                   {"faces_negative", e.num_faces_negative},
                   {"faces_degenerate", e.num_faces_degenerate},
                   {"max_transition_residual", e.max_transition_residual},
                   {"max_corner_shift", e.max_corner_shift},
                   {"snapped", e.num_snapped},
                   {"grid_vertices", e.grid_vertices_on_face + e.grid_vertices_on_edge + e.grid_vertices_on_vertex},
                   {"traces_through_folds", e.num_traces_through_folds},
                   {"faces_rejected", e.num_faces_rejected},
                   {"holes", e.num_holes},
                   {"cone_cells_dissolved", e.num_cone_cells_dissolved},
                   {"relax_seed_quads", e.relax_seed_quads},
                   {"relax_vertices_moved", e.relax_vertices_moved},
                   {"relax_max_displacement", e.relax_max_displacement},
                   {"min_scaled_jacobian_before_relax", e.min_scaled_jacobian_before_relax},
                   {"smooth_iterations", options.iterations},
                   {"cone_valence_mismatches", e.cone_valence_mismatches},
                   {"fold_repair_sectors", e.fold_repair_sectors},
                   {"inverted_quads_before_fix", e.num_inverted_quads},
                   {"inverted_quads_after_fix", e.num_inverted_quads_after_fix},
                   {"scaled_jacobian_min_before_fix", e.min_scaled_jacobian},
                   {"fix_vertices_moved", e.fix_vertices_moved},
                   {"fix_max_displacement", e.fix_max_displacement},
                   {"metrics", out.metrics},
                   {"metrics_file", kMetricsFile},
                   {"report_file", kExtractReportFile}};
    return make_artifact(std::move(out));
  };
  s.describe = describe_extract;
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
