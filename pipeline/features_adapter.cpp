#include "pipeline/features_adapter.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/hash.h"
#include "core/log.h"
#include "pipeline/config.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/mesh_artifact.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;
using stages::FeaturesOptions;
using O = FeaturesStageOptions;

const OptionTable<FeaturesStageOptions>& features_options_table() {
  static const auto table =
      OptionTable<O>("features")
          .number("sharp_angle_deg", &FeaturesOptions::sharp_angle_deg,
                  "An interior edge is sharp if its dihedral angle (between face normals, 0 = flat) exceeds "
                  "this; 180 disables detection.",
                  Range::between(0.0, 180.0))
          .number("corner_turn_angle_deg", &FeaturesOptions::corner_turn_angle_deg,
                  "A curve vertex where the curve turns by more than this (degrees) is a feature corner.",
                  Range::between(0.0, 180.0))
          .number("min_curve_length", &FeaturesOptions::min_curve_length,
                  "Drop non-boundary curves shorter than this fraction of the bounding-box diagonal (0 keeps all).",
                  Range::at_least(0.0))
          .number("min_feature_length", &FeaturesOptions::min_feature_length,
                  "Noise filter: drop a connected network of sharp edges shorter than this fraction of the "
                  "bounding-box diagonal (0 keeps all).",
                  Range::at_least(0.0))
          .number("max_feature_noise", &FeaturesOptions::max_feature_noise,
                  "Noise filter: drop a sharp-edge network whose surrounding band has a larger fraction of "
                  "noisy edges (1 keeps all).",
                  Range::between(0.0, 1.0))
          .number("noise_angle_fraction", &FeaturesOptions::noise_angle_fraction,
                  "Noise filter: a band edge is noisy if its dihedral angle exceeds this fraction of "
                  "sharp_angle_deg.",
                  Range::between(0.0, 1.0))
          .number("cusp_angle_deg", &FeaturesOptions::cusp_angle_deg,
                  "Cusp corners: where two constrained edges at a vertex bound a sector of faces narrower than "
                  "this (degrees), the sharp one of them is unflagged (aligning both is nearly infeasible); 0 "
                  "disables.",
                  Range::between(0.0, 89.0))
          .number("remesh_cusp_angle_deg", &FeaturesOptions::remesh_cusp_angle_deg,
                  "Cusp angle on a mesh remeshed for its slivers (remesh trigger slivers, the second pass): the "
                  "larger of this and cusp_angle_deg (the remesher widens narrow sectors: abc5's 1.4-degree horn "
                  "tips leave 15-17 degree sectors, where rsp failed); 0: cusp_angle_deg.",
                  Range::between(0.0, 89.0))
          .boolean("cusp_drop_branch", &FeaturesOptions::cusp_drop_branch,
                   "At a cusp, unflag the whole branch of the dropped edge up to its next junction or curve end "
                   "(no dangling curve end; measured: S5 and S9 converge, S26 no longer does), else only the edge.")
          .number("cusp_trim_width", &FeaturesOptions::cusp_trim_width,
                  "Without cusp_drop_branch, at a hairpin cusp (two constrained edges at the vertex): the dropped "
                  "curve is unflagged onwards while it is closer than this many mean constrained-edge lengths to "
                  "the kept curve, so its end faces a gap at least this wide; 0: the cusp edge only.",
                  Range::at_least(0.0))
          .boolean("cusp_trim_junctions", &FeaturesOptions::cusp_trim_junctions,
                   "Also trim at junction cusps (three or more constrained edges at the vertex), but only where the "
                   "trimmed chain reaches cusp_trim_width before a junction or curve end (else the cusp edge only).")
          .number("flip_obtuse_angle_deg", &FeaturesOptions::flip_obtuse_angle_deg,
                  "Before detection, flip an interior edge opposite a corner wider than this (degrees) when it is "
                  "not locally Delaunay and its two faces are nearly coplanar (cap triangles that stall the rsp "
                  "solve); user and boundary edges are kept; >= 180 disables.",
                  Range::between(90.0, 180.0))
          .number("flip_max_dihedral_deg", &FeaturesOptions::flip_max_dihedral_deg,
                  "Cap flips only where the two faces are within this angle (degrees) of coplanar, before and "
                  "after the flip.",
                  Range::between(0.0, 90.0))
          .integer_pairs("user_feature_edges", &FeaturesOptions::user_feature_edges,
                         "Extra constrained edges as vertex-id pairs of the loaded mesh, e.g. [[0, 1], [1, 2]].",
                         Range::at_least(0))
          .path("feature_edges_file", &FeaturesOptions::feature_edges_file,
                "File of extra feature edges: lines \"i j\" (0-based) and/or OBJ \"l\" polylines; \"\" for none.")
          .boolean("refine", &FeaturesOptions::refine,
                   "Split triangles / edges so that no triangle has two constrained edges and no free edge "
                   "joins two curves.")
          .number("refine_barycentre_min_apex_deg", &FeaturesOptions::refine_barycentre_min_apex_deg,
                  "Refinement: a triangle with two constrained edges meeting at less than this angle (degrees) gets "
                  "its free edge split instead of a barycentre split (no cap at a narrow apex); 0: always the "
                  "barycentre (the authors' rule).",
                  Range::between(0.0, 180.0))
          .boolean("refine_flip_slivers", &FeaturesOptions::refine_flip_slivers,
                   "Refinement: after the splits, flip free edges next to the new vertices while that raises the "
                   "minimum angle and keeps the refinement's guarantees.")
          .number("refine_flip_max_dihedral_deg", &FeaturesOptions::refine_flip_max_dihedral_deg,
                  "Refinement flips only where the two faces are within this angle (degrees) of coplanar.",
                  Range::between(0.0, 90.0))
          .number("refine_flip_below_angle_deg", &FeaturesOptions::refine_flip_below_angle_deg,
                  "Refinement flips only in quads with an angle below this (degrees; 180: all).",
                  Range::between(0.0, 180.0))
          .enumeration<stages::FeaturesRemesh>(
              "remesh", &FeaturesOptions::remesh,
              {{"off", stages::FeaturesRemesh::off}, {"auto", stages::FeaturesRemesh::automatic},
               {"on", stages::FeaturesRemesh::on}},
              "Feature-preserving isotropic remeshing (CGAL) before the refinement: kept sharp edges, boundary "
              "and feature corners are preserved, vertices are projected onto the input. auto: when more "
              "than remesh_trigger_fraction of the faces have a corner below remesh_trigger_angle_deg (raw CAD "
              "tessellations), on narrow converging strips (remesh_trigger_strip_*) or on many midpoint splits "
              "between curves (remesh_trigger_split_*); not with user feature edges (auto skips, on is an error).")
          .integer<int>("remesh_faces", &FeaturesOptions::remesh_faces,
                        "Target triangle count of the remeshing of the whole input (a connected component gets its "
                        "area share, at least 500).",
                        Range::between(1, 10000000))
          .integer<int>("remesh_iterations", &FeaturesOptions::remesh_iterations,
                        "Iterations of the isotropic remeshing.", Range::between(1, 100))
          .number("remesh_putback_max_turn_deg", &FeaturesOptions::remesh_putback_max_turn_deg,
                  "After remeshing, a vertex on a kept curve or boundary is moved back onto the input curve only where "
                  "the input polyline turns by at most this much (degrees) around the nearest segment: finely sampled "
                  "CAD curves are restored exactly, coarse polygons (MAMBO M4 / M5) keep the remesher's chords, where "
                  "a put-back made new corners and rsp failed. 180 = everywhere.",
                  Range::between(0.0, 180.0))
          .number("remesh_trigger_angle_deg", &FeaturesOptions::remesh_trigger_angle_deg,
                  "remesh = auto: a face is a sliver if its smallest corner is below this (degrees).",
                  Range::between(0.0, 60.0))
          .number("remesh_trigger_fraction", &FeaturesOptions::remesh_trigger_fraction,
                  "remesh = auto: remesh when more than this fraction of the faces are slivers.",
                  Range::between(0.0, 1.0))
          .integer<int>("remesh_trigger_strip_rungs", &FeaturesOptions::remesh_trigger_strip_rungs,
                        "remesh = auto: also remesh when a run of at least this many narrow converging strip edges "
                        "(free edges sharing triangles between two feature curves) exists (mambo_S1_evocube 5, M4 3, "
                        "M5 3; M9 2; other MAMBO models and organic meshes 0 or 1); 0: off.",
                        Range::at_least(0))
          .number("remesh_trigger_strip_angle_deg", &FeaturesOptions::remesh_trigger_strip_angle_deg,
                  "Narrow-strip trigger: a strip edge counts when the two curves meet at this angle (degrees) or "
                  "more at its ends.",
                  Range::between(0.0, 90.0))
          .number("remesh_trigger_strip_gap", &FeaturesOptions::remesh_trigger_strip_gap,
                  "Narrow-strip trigger: a strip edge counts when it is at most this many mean curve-edge lengths "
                  "long.",
                  Range::greater_than(0.0))
          .number("remesh_trigger_split_fraction", &FeaturesOptions::remesh_trigger_split_fraction,
                  "remesh = auto: also remesh when the refinement would make more midpoint splits (free edges "
                  "joining two curve vertices), not counting those at a feature corner, than this fraction of the "
                  "constrained edges (MAMBO M8 0.27, M9 0.32, other MAMBO models <= 0.02); 0: off.",
                  Range::at_least(0.0))
          .integer<int>("remesh_trigger_split_corners", &FeaturesOptions::remesh_trigger_split_corners,
                        "Midpoint-split trigger: and at least this many such free edges end at a feature corner "
                        "(M8 8, M9 0); 0: the fraction alone.",
                        Range::at_least(0))
          .number("remesh_split_min_face_ratio", &FeaturesOptions::remesh_split_min_face_ratio,
                  "Midpoint-split trigger: the remesh target is at least this many triangles per input triangle "
                  "(never coarser than the input; M8: 42400 -> 47280 faces); 0: remesh_faces alone.",
                  Range::between(0.0, 100.0))
          .boolean("write_debug_obj", &O::write_debug_obj,
                   "Also store features.obj (mesh, curves as l lines, corners as p records, user units) in "
                   "the cache entry; its path is printed.");
  return table;
}

namespace {

std::string describe_features(const Json& s) {
  if (!s.contains("curves")) return "";
  std::ostringstream os;
  if (s.value("remeshed", false))
    os << "remeshed " << s.value("input_faces", 0) << " -> " << s.value("remesh_faces", 0) << " faces ("
       << std::lround(100.0 * s.value("sliver_fraction", 0.0)) << "% slivers, trigger "
       << s.value("remesh_trigger", std::string("?")) << "), ";
  os << s.value("sharp_edges", 0) << " sharp edges (" << s.value("sharp_edges_kept", 0) << " kept), "
     << s.value("curves", 0) << " curve(s), " << s.value("corners", 0) << " corner(s), "
     << s.value("dropped_curves", 0) << " dropped curve(s), " << s.value("splits", 0) << " split(s); "
     << s.value("vertices", 0) << " vertices, " << s.value("faces", 0) << " triangles";
  return os.str();
}

}  // namespace

void register_features_stage(StageRegistry& registry) {
  registry.add_codec(feature_mesh_artifact_codec());
  StageDef s;
  s.name = "features";
  s.version = 10;  // 10: midpoint-split remesh trigger (at the input density), remesh_cusp_angle_deg after a slivers remesh; 9: curve put-back only where the input curve is fine (remesh_putback_max_turn_deg); 8: narrow-strip remesh trigger; 7: remeshed curve vertices put back onto the input curves; 2: narrow feature sectors refined to >= 4 faces; 3: cap flips; 4: cusp trimming;
                  // 5: junction cusp trimming, refinement flip / apex options; 6: remeshing of sliver inputs
  s.options = &features_options_table();
  s.inputs = {"load"};
  s.output = kFeatureMeshArtifactType;
  s.doc = "Detect sharp edges (dihedral angle), boundary and user edges, feature curves and corners; refine the "
          "mesh so the alignment constraints are compatible.";
  // A feature edge file is an input: its content is part of the key.
  s.external_key = [](const Config& config) {
    const std::string file = config.stage_options("features").value("feature_edges_file", "");
    if (file.empty()) return Json::object();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      throw Error(ErrorCode::missing_input, "cannot open feature edge file '" + file + "'");
    }
    return Json{{"feature_edges_sha256", core::sha256_file_hex(file)}};
  };
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    const FeaturesStageOptions options = features_options_table().to_struct(ctx.options);
    const auto& in = artifact_value<MeshArtifact>(ctx.inputs.at(0), "load");
    stages::FeaturesReport r;
    FeatureMeshArtifact out;
    stages::FeaturesOptions o = options;
    // remesh_faces is for the whole input: a component gets its area share (at least 500 triangles).
    o.remesh_faces = std::max(500, int(std::lround(options.remesh_faces * in.area_share)));
    out.features = stages::detect_features(in.mesh, o, &r);
    out.transform = in.transform;
    ctx.summary = {{"sharp_edges", r.num_sharp_edges},
                   {"sharp_edges_kept", r.num_sharp_edges_kept},
                   {"sharp_edges_dropped", r.num_sharp_edges_dropped},
                   {"sharp_networks", r.num_sharp_networks},
                   {"networks_kept", r.num_networks_kept},
                   {"networks_dropped_short", r.num_networks_dropped_short},
                   {"networks_dropped_noisy", r.num_networks_dropped_noisy},
                   {"boundary_edges", r.num_boundary_edges},
                   {"user_edges", r.num_user_edges},
                   {"constrained_edges", r.num_constrained_edges},
                   {"curves", r.num_curves},
                   {"corners", r.num_feature_corners},
                   {"cusp_edges_dropped", r.num_cusp_edges_dropped},
                   {"cap_flips", r.num_cap_flips},
                   {"wedge_splits", r.num_wedge_splits},
                   {"sliver_flips", r.num_sliver_flips},
                   {"dropped_curves", r.num_dropped_curves},
                   {"dropped_curve_edges", r.num_dropped_edges},
                   {"barycentre_splits", r.num_barycentre_splits},
                   {"midpoint_splits", r.num_midpoint_splits},
                   {"splits", r.num_barycentre_splits + r.num_midpoint_splits},
                   {"input_vertices", r.num_input_vertices},
                   {"input_faces", r.num_input_faces},
                   {"vertices", r.num_output_vertices},
                   {"faces", r.num_output_faces},
                   {"remeshed", r.remeshed},
                   {"remesh_trigger", r.remesh_trigger},
                   {"trigger_midpoint_splits", r.trigger_midpoint_splits},
                   {"trigger_constrained_edges", r.trigger_constrained_edges},
                   {"trigger_corner_strip_edges", r.trigger_corner_strip_edges},
                   {"strip_longest_run", r.strip_longest_run},
                   {"strip_converging_rungs", r.strip_converging_rungs},
                   {"sliver_fraction", r.sliver_fraction},
                   {"remesh_faces", r.num_remesh_faces},
                   {"remesh_max_distance", r.remesh_max_distance},
                   {"remesh_vertices_off_curves", r.remesh_vertices_off_curves},
                   {"remesh_vertices_on_coarse_curves", r.remesh_vertices_on_coarse_curves},
                   {"remesh_seconds", r.remesh_seconds}};
    if (options.write_debug_obj) {
      if (ctx.config.cache.enabled) {
        out.write_debug_obj = true;
        ctx.summary["debug_obj"] = kFeaturesDebugObj;  // file name inside the cache entry
      } else {
        core::log_warn("features: write_debug_obj needs the cache (the OBJ goes into the cache entry); not written");
      }
    }
    return make_artifact(std::move(out));
  };
  s.describe = describe_features;
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
