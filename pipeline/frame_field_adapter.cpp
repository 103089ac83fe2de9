#include "pipeline/frame_field_adapter.h"

#include <cmath>
#include <map>
#include <sstream>

#include "core/log.h"
#include "pipeline/config.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/frame_field_artifact.h"

namespace rsp::pipeline {
using stages::FrameFieldMode;
using stages::FrameFieldOptions;
using O = FrameFieldStageOptions;

const OptionTable<FrameFieldStageOptions>& frame_field_options_table() {
  static const auto table =
      OptionTable<O>("frame_field")
          .enumeration<FrameFieldMode>("mode", &FrameFieldOptions::mode,
                                       {{"smooth", FrameFieldMode::smooth},
                                        {"curvature", FrameFieldMode::curvature},
                                        {"prescribed_cones", FrameFieldMode::prescribed_cones}},
                                       "How the cross field is computed: smoothest field aligned to the features, "
                                       "principal curvature directions, or a trivial connection with the given cones.")
          .boolean("align_to_features", &FrameFieldOptions::align_to_features,
                   "Fix faces next to constrained edges to the edge direction (false: free field).")
          .integer<int>("max_power_iterations", &FrameFieldOptions::max_power_iterations,
                        "Inverse power iterations of the smoothest field (meshes without constraints).",
                        Range::between(1, 100000))
          .number("power_tolerance", &FrameFieldOptions::power_tolerance,
                  "Relative change of the Rayleigh quotient that stops the power iterations.",
                  Range::open_closed(0.0, 1.0))
          .integer<int>("smoothing_steps", &FrameFieldOptions::smoothing_steps,
                        "Heat-flow normalisation steps after the solve (0: none).", Range::between(0, 10000))
          .number("smoothing_time", &FrameFieldOptions::smoothing_time,
                  "Diffusion time per smoothing step, relative to the total area.", Range::greater_than(0.0))
          .integer<int>("seed_face", &FrameFieldOptions::seed_face,
                        "Root face of the BFS labelling of the reference frame (must be < the face count).",
                        Range::at_least(0))
          .number("wedge_turn_angle_deg", &FrameFieldOptions::wedge_turn_angle_deg,
                  "Sectors narrower than this (degrees) between two constrained edges at a vertex get a cross "
                  "that turns a quarter across them, so the two edges take different axes (a quad corner) "
                  "instead of collapsing the sector in uv; needs features.refine. 0 disables.",
                  Range::between(0.0, 90.0))
          .boolean("canonical_odd_cone_cuts", &FrameFieldOptions::canonical_odd_cone_cuts,
                   "Odd cones off the constraints whose ring is all fixed start their corner-sign cut at a corner "
                   "chosen by geometry (widest corner, then longest edge), not by the corner numbering: a "
                   "shuffled copy of the mesh gives the same cut.")
          .boolean("round_sector_turns", &FrameFieldOptions::round_sector_turns,
                   "mode smooth: a sector between constrained edges whose quarter turns are clearly off its "
                   "3D angle (by > 10 deg more than max(1, round(angle / 90)), or zero) gets the rounded turn "
                   "prescribed, and the field is solved again.")
          .number("curvature_diffusion_time", &FrameFieldOptions::curvature_diffusion_time,
                  "mode curvature: implicit diffusion time, relative to the total area.", Range::at_least(0.0))
          .number("curvature_gaussian_epsilon", &FrameFieldOptions::curvature_gaussian_epsilon,
                  "mode curvature: eps of the diffusion rate 1 / (abs(K) + eps), K the Gaussian curvature at total area 1.",
                  Range::greater_than(0.0))
          .number("curvature_aspect_epsilon", &FrameFieldOptions::curvature_aspect_epsilon,
                  "mode curvature: regulariser e of the aspect r = (abs(k_max) + e) / (abs(k_min) + e).",
                  Range::greater_than(0.0))
          .number("max_curvature_aspect", &FrameFieldOptions::max_curvature_aspect,
                  "mode curvature: clamp of the aspect r (>= 1).", Range::at_least(1.0))
          .integer_pairs("cones", &FrameFieldOptions::cones,
                         "mode prescribed_cones: [vertex, k] pairs, a cone of index k/4 at that interior vertex; "
                         "on a closed mesh the k sum to 4 chi.")
          .boolean("write_debug_obj", &O::write_debug_obj,
                   "Also store frame_field.obj (two segments per face, cones as p records, user units) in the "
                   "cache entry; its path is printed.");
  return table;
}

namespace {

Json cone_list(const std::vector<int>& vertices, const std::vector<double>& index) {
  Json a = Json::array();
  for (int v : vertices) a.push_back({{"vertex", v}, {"index", index.at(v)}});
  return a;
}

std::string describe_frame_field(const Json& s) {
  if (!s.contains("num_cones")) return "";
  // Cone counts by index, e.g. "8 cones (+1/4 x8)".
  std::map<int, int> by_quarter;
  for (const auto& c : s.value("cones", Json::array())) by_quarter[int(std::lround(4 * c["index"].get<double>()))]++;
  std::ostringstream os;
  os << s.value("mode", std::string()) << ", " << s.value("num_cones", 0) << " cone(s)";
  if (!by_quarter.empty()) {
    os << " (";
    bool first = true;
    for (const auto& [q, n] : by_quarter) {
      os << (first ? "" : ", ") << (q > 0 ? "+" : "") << q << "/4 x" << n;
      first = false;
    }
    os << ")";
  }
  os << ", " << s.value("num_odd_cones", 0) << " odd, " << s.value("num_boundary_cones", 0) << " on the boundary, "
     << s.value("fixed_faces", 0) << " fixed faces, energy " << s.value("energy", 0.0);
  return os.str();
}

}  // namespace

void register_frame_field_stage(StageRegistry& registry) {
  registry.add_codec(frame_field_artifact_codec());
  StageDef s;
  s.name = "frame_field";
  s.version = 3;  // 2: narrow wedges turn a quarter, sector turns rounded; 3: canonical odd cone cuts
  s.options = &frame_field_options_table();
  s.inputs = {"features"};
  s.output = kFrameFieldArtifactType;
  s.doc = "Cross field on the feature mesh, then the reference frame: per-face angle, edge jumps, omega0, corner "
          "signs and cone indices.";
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    const FrameFieldStageOptions options = frame_field_options_table().to_struct(ctx.options);
    const auto& in = artifact_value<FeatureMeshArtifact>(ctx.inputs.at(0), "features");
    stages::FrameFieldReport r;
    FrameFieldArtifact out;
    out.field = stages::compute_frame_field(in.features, options, &r);
    const stages::FrameField& f = out.field;
    Json odd = Json::array();
    for (std::size_t v = 0; v < f.vertex_odd_cone.size(); ++v) {
      if (f.vertex_odd_cone[v]) odd.push_back(int(v));
    }
    ctx.summary = {{"mode", r.mode},
                   {"num_cones", r.num_cones},
                   {"cones", cone_list(f.cones, f.vertex_index)},
                   {"num_odd_cones", r.num_odd_cones},
                   {"odd_cones", odd},
                   {"num_boundary_cones", r.num_boundary_cones},
                   {"boundary_cones", cone_list(f.boundary_cones, f.vertex_index)},
                   {"index_sum", r.index_sum},
                   {"fixed_faces", r.num_fixed_faces},
                   {"conflicting_faces", r.num_conflicting_faces},
                   {"narrow_sectors", r.num_narrow_sectors},
                   {"turned_sectors", r.num_turned_sectors},
                   {"wedge_faces", r.num_wedge_faces},
                   {"sectors", r.num_sectors},
                   {"rounded_sectors", r.num_rounded_sectors},
                   {"unrounded_sectors", r.num_unrounded_sectors},
                   {"jumps", r.num_jumps},
                   {"energy", r.energy},
                   {"max_alignment_error", r.max_alignment_error},
                   {"power_iterations", r.power_iterations},
                   {"solver_backend", r.solver_backend},
                   {"mean_anisotropy", r.mean_anisotropy},
                   {"max_abs_curvature_aspect", r.max_abs_curvature_aspect},
                   {"max_connection_adjustment", r.max_connection_adjustment},
                   {"generator_rows", r.num_generator_rows}};
    if (options.write_debug_obj) {
      if (ctx.config.cache.enabled) {
        out.debug_mesh = std::make_shared<const core::Mesh>(feature_mesh_in_user_units(in).mesh);
        ctx.summary["debug_obj"] = kFrameFieldDebugObj;  // file name inside the cache entry
      } else {
        core::log_warn("frame_field: write_debug_obj needs the cache (the OBJ goes into the cache entry); not written");
      }
    }
    return make_artifact(std::move(out));
  };
  s.describe = describe_frame_field;
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
