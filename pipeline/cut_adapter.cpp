#include "pipeline/cut_adapter.h"

#include <sstream>

#include "core/halfedge.h"
#include "core/log.h"
#include "pipeline/config.h"
#include "pipeline/cut_artifact.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/frame_field_artifact.h"

namespace rsp::pipeline {
using core::Error;
using core::ErrorCode;
using O = CutStageOptions;

const OptionTable<CutStageOptions>& cut_options_table() {
  static const auto table =
      OptionTable<O>("cut")
          .integer<int>("seed_face", &stages::CutOptions::seed_face,
                        "Root face of the dual BFS spanning tree (must be < the face count).", Range::at_least(0))
          .boolean("prune", &stages::CutOptions::prune,
                   "Remove dangling cut branches at regular interior vertices.")
          .boolean("write_debug_obj", &O::write_debug_obj,
                   "Also store cut.obj (mesh, one l line per cut arc, user units) in the cache entry; its path "
                   "is printed.");
  return table;
}

namespace {

std::string describe_cut(const Json& s) {
  if (!s.contains("cut_edges")) return "";
  std::ostringstream os;
  os << s.value("cut_edges", 0) << " cut edges (" << s.value("pruned_edges", 0) << " pruned), " << s.value("arcs", 0)
     << " arc(s), " << s.value("nodes", 0) << " node(s), " << s.value("copies", 0) << " vertex copies; cut mesh chi "
     << s.value("cut_mesh_euler_characteristic", 0) << ", " << s.value("cut_mesh_boundary_loops", 0)
     << " boundary loop(s)";
  return os.str();
}

}  // namespace

void register_cut_stage(StageRegistry& registry) {
  registry.add_codec(cut_artifact_codec());
  StageDef s;
  s.name = "cut";
  s.version = 1;
  s.options = &cut_options_table();
  s.inputs = {"features", "frame_field"};
  s.output = kCutArtifactType;
  s.doc = "Cut the surface to a topological disk through every cone along jump edges (RSP_MATH 6.2).";
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    const CutStageOptions options = cut_options_table().to_struct(ctx.options);
    const auto& fma = artifact_value<FeatureMeshArtifact>(ctx.inputs.at(0), "features");
    const auto& field = artifact_value<FrameFieldArtifact>(ctx.inputs.at(1), "frame_field").field;
    const core::Mesh& mesh = fma.features.mesh;
    if (options.seed_face >= mesh.num_faces()) {
      throw Error(ErrorCode::bad_input_data, "stages.cut.seed_face " + std::to_string(options.seed_face) +
                                                 " out of range (the mesh has " + std::to_string(mesh.num_faces()) +
                                                 " faces)");
    }
    const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
    CutArtifact out;
    out.cut = stages::build_cut_graph(topo, field, options);
    const stages::CutGraph& c = out.cut;
    const stages::CutCheck check = stages::check_cut_graph(topo, field, c);
    if (!check.ok()) {
      throw Error(ErrorCode::stage_failed, "the cut is not a disk through every cone: " + check.summary());
    }
    int nodes = 0;
    for (char n : c.vertex_is_node) nodes += n;
    ctx.summary = {{"cut_edges", c.num_cut_edges},
                   {"pruned_edges", c.num_pruned_edges},
                   {"arcs", int(c.arcs.size())},
                   {"nodes", nodes},
                   {"copies", c.num_copies()},
                   {"cut_mesh_vertices", check.cut_mesh_vertices},
                   {"cut_mesh_edges", check.cut_mesh_edges},
                   {"cut_mesh_faces", check.cut_mesh_faces},
                   {"cut_mesh_euler_characteristic", check.euler_characteristic},
                   {"cut_mesh_boundary_loops", check.boundary_loops},
                   {"cycle_rank", check.cycle_rank}};
    if (options.write_debug_obj) {
      if (ctx.config.cache.enabled) {
        out.debug_mesh = std::make_shared<const core::Mesh>(feature_mesh_in_user_units(fma).mesh);
        ctx.summary["debug_obj"] = kCutDebugObj;
      } else {
        core::log_warn("cut: write_debug_obj needs the cache (the OBJ goes into the cache entry); not written");
      }
    }
    return make_artifact(std::move(out));
  };
  s.describe = describe_cut;
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
