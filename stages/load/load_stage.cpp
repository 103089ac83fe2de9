#include "stages/load/load_stage.h"

#include <string>

#include "core/error.h"
#include "core/mesh_repair.h"

namespace rsp::stages {
namespace {

std::string id_list(const std::vector<int>& ids, size_t max_shown = 8) {
  std::string s;
  for (size_t i = 0; i < ids.size() && i < max_shown; ++i) s += (i ? ", " : "") + std::to_string(ids[i]);
  if (ids.size() > max_shown) s += ", ...";
  return s;
}

}  // namespace

LoadResult load_mesh(const std::string& path, const LoadOptions& options) {
  LoadResult result;
  core::ReadOptions read_options;
  read_options.stl_weld_relative = options.stl_weld_relative;
  result.mesh = core::read_mesh(path, &result.read_report, read_options);
  RepairSummary& rs = result.repairs;
  rs.vertices_welded = result.read_report.vertices_welded;
  std::vector<std::string> repairs;

  try {
    // Soups in the other formats: duplicate corners on open edges (STL is welded by the reader).
    if (result.read_report.format != "stl" && options.weld_relative > 0) {
      const core::WeldReport w = core::weld_open_edge_vertices(result.mesh, options.weld_relative);
      rs.vertices_welded += w.vertices_merged;
      rs.faces_collapsed += w.faces_collapsed;
      if (w.vertices_merged > 0)
        repairs.push_back("welded " + std::to_string(w.vertices_merged) +
                          " duplicate vertices on open edges (tolerance " + std::to_string(w.tolerance) +
                          " = weld_relative * bbox diagonal)");
    }
    if (result.read_report.format == "stl") {  // facets whose corners the STL welding merged
      const int n = core::remove_collapsed_faces(result.mesh);
      rs.faces_collapsed += n;
    }
    if (rs.faces_collapsed > 0)
      repairs.push_back("removed " + std::to_string(rs.faces_collapsed) +
                        " faces that welding collapsed (two corners merged)");
    if (options.fix_orientation) {
      const core::OrientReport o = core::orient_consistently(result.mesh);
      rs.faces_flipped = o.faces_flipped;
      if (o.faces_flipped > 0)
        repairs.push_back("flipped " + std::to_string(o.faces_flipped) + " faces to a consistent orientation in " +
                          std::to_string(o.components_changed) + " component(s)");
    }
    if (options.split_nonmanifold_vertices) {
      const core::SplitReport sp = core::split_nonmanifold_vertices(result.mesh);
      rs.nonmanifold_vertices_split = sp.vertices_split;
      rs.vertices_added_by_split = sp.vertices_added;
      rs.split_vertex_ids = sp.split_vertex_ids;
      if (sp.vertices_split > 0)
        repairs.push_back("split " + std::to_string(sp.vertices_split) + " non-manifold vertices (" +
                          id_list(sp.split_vertex_ids) + "; 0-based) into " +
                          std::to_string(sp.vertices_split + sp.vertices_added) +
                          " vertices, one per fan of faces (surfaces touching at a point)");
    }
  } catch (const core::Error& e) {
    throw core::Error(e.code(), path + ": " + e.what());
  }

  core::ValidationOptions validation_options;
  validation_options.allow_multiple_components = options.allow_multiple_components;
  validation_options.degenerate_area_relative = options.degenerate_area_relative;
  validation_options.remove_unreferenced_vertices = options.remove_unreferenced_vertices;
  try {
    result.validation = core::validate_mesh(result.mesh, validation_options);
  } catch (const core::Error& e) {  // validation messages name elements; add which file they are in
    throw core::Error(e.code(), path + ": " + e.what());
  }
  result.validation.warnings.insert(result.validation.warnings.begin(), repairs.begin(), repairs.end());

  if (options.normalize) result.transform = core::normalize_area(result.mesh);
  return result;
}

}  // namespace rsp::stages
