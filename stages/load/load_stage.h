// The `load` stage: read a mesh file, validate it, normalize it to total area 1.
// Output artifact: a validated triangle mesh plus the transform back to the user's units.
#pragma once
#include <string>

#include "core/mesh.h"
#include "core/mesh_io.h"
#include "core/validate.h"

namespace rsp::stages {

struct LoadOptions {
  bool allow_multiple_components = false;   // accept meshes with several connected components
  double degenerate_area_relative = 1e-12;  // triangle area <= this * (bbox diagonal)^2 is rejected as degenerate
  double stl_weld_relative = 1e-7;          // STL corners closer than this * bbox diagonal are merged
  bool remove_unreferenced_vertices = true; // drop vertices no face uses (count reported)
  bool normalize = true;                    // translate/scale to total area 1 (ARCHITECTURE.md: compute on a normalized copy)
};

struct LoadResult {
  core::Mesh mesh;                      // validated; normalized when options.normalize
  core::NormalizeTransform transform;   // user units -> mesh coordinates (identity when not normalized)
  core::ReadReport read_report;         // format, face counts, triangulated polygons, welded vertices
  core::ValidationReport validation;    // V, E, F, boundary loops, components, chi, genus
};

// Throws core::Error: missing_input (file missing/unreadable), bad_input_data (unsupported format,
// malformed file, or a failed validation check; the message names the offending element).
LoadResult load_mesh(const std::string& path, const LoadOptions& options = {});

}  // namespace rsp::stages
