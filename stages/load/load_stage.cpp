#include "stages/load/load_stage.h"

#include "core/error.h"

namespace rsp::stages {

LoadResult load_mesh(const std::string& path, const LoadOptions& options) {
  LoadResult result;
  core::ReadOptions read_options;
  read_options.stl_weld_relative = options.stl_weld_relative;
  result.mesh = core::read_mesh(path, &result.read_report, read_options);

  core::ValidationOptions validation_options;
  validation_options.allow_multiple_components = options.allow_multiple_components;
  validation_options.degenerate_area_relative = options.degenerate_area_relative;
  validation_options.remove_unreferenced_vertices = options.remove_unreferenced_vertices;
  try {
    result.validation = core::validate_mesh(result.mesh, validation_options);
  } catch (const core::Error& e) {  // validation messages name elements; add which file they are in
    throw core::Error(e.code(), path + ": " + e.what());
  }

  if (options.normalize) result.transform = core::normalize_area(result.mesh);
  return result;
}

}  // namespace rsp::stages
