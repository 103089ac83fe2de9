#include "pipeline/load_adapter.h"

#include <cctype>
#include <filesystem>

#include "core/hash.h"
#include "core/log.h"
#include "pipeline/config.h"
#include "pipeline/mesh_artifact.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;
using stages::LoadOptions;

const OptionTable<LoadOptions>& load_options_table() {
  static const auto table =
      OptionTable<LoadOptions>("load")
          .boolean("allow_multiple_components", &LoadOptions::allow_multiple_components,
                   "Accept meshes with several connected components: each is remeshed on its own with the same "
                   "target density and the output holds all of them (false: such meshes are rejected).")
          .number("degenerate_area_relative", &LoadOptions::degenerate_area_relative,
                  "A triangle with area <= this * (bounding-box diagonal)^2 is rejected as degenerate.",
                  Range::between(0.0, 1e-2))
          .enumeration("small_components", &LoadOptions::small_components,
                       {{"keep", stages::SmallComponents::keep}, {"drop", stages::SmallComponents::drop}},
                       "A component too small for one quad at the target size is kept as its input triangles "
                       "(the output is then not pure quad) or dropped; either way it is reported.")
          .enumeration("failed_components", &LoadOptions::failed_components,
                       {{"fail", stages::FailedComponents::fail}, {"keep", stages::FailedComponents::keep}},
                       "Several components: when a later stage fails on one component, the run fails (exit "
                       "status of that stage) or that component is kept as its input triangles and reported.")
          .number("stl_weld_relative", &LoadOptions::stl_weld_relative,
                  "STL corners closer than this * bounding-box diagonal are merged into one vertex.",
                  Range::between(0.0, 1e-2))
          .number("weld_relative", &LoadOptions::weld_relative,
                  "OBJ/OFF/PLY soups: vertices on open edges closer than this * bounding-box diagonal are merged "
                  "(the count is reported; 0 disables).",
                  Range::between(0.0, 1e-2))
          .boolean("fix_orientation", &LoadOptions::fix_orientation,
                   "Flip faces to a consistent orientation when the surface is orientable (count reported); "
                   "false: inconsistent orientation is an error.")
          .boolean("split_nonmanifold_vertices", &LoadOptions::split_nonmanifold_vertices,
                   "Give each fan of faces at a vertex where sheets touch its own vertex (surface unchanged, "
                   "ids reported); false: such vertices are an error.")
          .boolean("remove_unreferenced_vertices", &LoadOptions::remove_unreferenced_vertices,
                   "Drop vertices that no face uses (the count is reported).")
          .boolean("normalize", &LoadOptions::normalize,
                   "Compute on a copy translated to its centroid and scaled to total area 1.");
  return table;
}

namespace {

double user_surface_area(const core::Mesh& mesh, const core::NormalizeTransform& t) {
  return core::surface_area(mesh) / (t.scale * t.scale);
}

}  // namespace

void register_load_stage(StageRegistry& registry) {
  bool have_codec = true;
  try {
    registry.codec(kMeshArtifactType);
  } catch (const Error&) {
    have_codec = false;
  }
  if (!have_codec) registry.add_codec(mesh_artifact_codec());

  StageDef s;
  s.name = "load";
  s.version = 2;  // 2: repairs (weld, orientation, non-manifold vertex split)
  s.options = &load_options_table();
  s.output = kMeshArtifactType;
  s.doc = "Read the input mesh (OBJ, OFF, PLY, STL), validate it, normalize it to total area 1.";
  // The cache key follows the file's content (and its extension, which selects the reader).
  s.external_key = [](const Config& config) {
    if (config.input.empty()) {
      throw Error(ErrorCode::bad_config, "no input mesh: set \"input\" in the config or pass --input");
    }
    std::error_code ec;
    if (!fs::exists(config.input, ec)) {
      throw Error(ErrorCode::missing_input, config.input + ": input mesh file does not exist");
    }
    if (fs::is_directory(config.input, ec)) {
      throw Error(ErrorCode::missing_input, config.input + ": input mesh path is a directory, not a file");
    }
    std::string ext = fs::path(config.input).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return Json{{"input_sha256", core::sha256_file_hex(config.input)}, {"input_extension", ext}};
  };
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    LoadOptions options = load_options_table().to_struct(ctx.options);
    stages::LoadResult r = stages::load_mesh(ctx.config.input, options);
    for (const auto& w : r.read_report.warnings) core::log_warn("load: " + w);
    for (const auto& w : r.validation.warnings) core::log_warn("load: " + w);
    Json warnings = Json::array();
    for (const auto& w : r.read_report.warnings) warnings.push_back(w);
    for (const auto& w : r.validation.warnings) warnings.push_back(w);
    ctx.summary = {{"format", r.read_report.format},
                   {"vertices", r.validation.num_vertices},
                   {"faces", r.validation.num_faces},
                   {"edges", r.validation.num_edges},
                   {"boundary_loops", r.validation.num_boundary_loops},
                   {"components", r.validation.num_components},
                   {"euler_characteristic", r.validation.euler_characteristic},
                   {"genus", r.validation.genus},
                   {"polygons_triangulated", r.read_report.polygons_triangulated},
                   {"vertices_welded", r.repairs.vertices_welded},
                   {"faces_collapsed_by_welding", r.repairs.faces_collapsed},
                   {"faces_flipped", r.repairs.faces_flipped},
                   {"nonmanifold_vertices_split", r.repairs.nonmanifold_vertices_split},
                   {"split_vertex_ids", r.repairs.split_vertex_ids},
                   {"unreferenced_vertices_removed", r.validation.unreferenced_vertices_removed},
                   {"surface_area", user_surface_area(r.mesh, r.transform)},
                   {"warnings", warnings}};
    return make_artifact(MeshArtifact{std::move(r.mesh), r.transform});
  };
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
