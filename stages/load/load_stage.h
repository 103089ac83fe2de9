// The `load` stage: read a mesh file, validate it, normalize it to total area 1.
// Output artifact: a validated triangle mesh plus the transform back to the user's units.
#pragma once
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mesh_io.h"
#include "core/validate.h"

namespace rsp::stages {

enum class SmallComponents { keep, drop };  // components too small for one quad at the target size
enum class FailedComponents { fail, keep };  // a component whose remeshing fails: the run fails, or it is kept

struct LoadOptions {
  bool allow_multiple_components = true;    // accept several connected components (each remeshed on its own)
  SmallComponents small_components = SmallComponents::keep;  // kept as input triangles, or dropped (reported)
  FailedComponents failed_components = FailedComponents::fail;  // several components: one failing stage fails the run
  double degenerate_area_relative = 1e-12;  // triangle area <= this * (bbox diagonal)^2 is rejected as degenerate
  double stl_weld_relative = 1e-7;          // STL corners closer than this * bbox diagonal are merged
  bool remove_unreferenced_vertices = true; // drop vertices no face uses (count reported)
  double weld_relative = 1e-7;              // OBJ/OFF/PLY: open-edge vertices closer than this * bbox diagonal are merged (0: off)
  bool fix_orientation = true;              // flip faces to a consistent orientation (BFS) when orientable
  bool split_nonmanifold_vertices = true;   // give each fan at a vertex where sheets touch its own vertex
  bool normalize = true;                    // translate/scale to total area 1 (ARCHITECTURE.md: compute on a normalized copy)
};

// What load repaired (all counts are also warnings in the validation report).
struct RepairSummary {
  int vertices_welded = 0;          // STL corner welding plus open-edge welding of other formats
  int faces_collapsed = 0;          // faces removed because welding merged two of their corners
  int faces_flipped = 0;            // orientation repair
  int nonmanifold_vertices_split = 0;
  int vertices_added_by_split = 0;
  std::vector<int> split_vertex_ids;  // input ids (0-based) of the split vertices
};

struct LoadResult {
  core::Mesh mesh;                      // validated; normalized when options.normalize
  core::NormalizeTransform transform;   // user units -> mesh coordinates (identity when not normalized)
  core::ReadReport read_report;         // format, face counts, triangulated polygons, welded vertices
  core::ValidationReport validation;    // V, E, F, boundary loops, components, chi, genus
  RepairSummary repairs;
};

// Read, repair (weld, orient, split non-manifold vertices; see core/mesh_repair.h), validate,
// normalize. Throws core::Error: missing_input (file missing/unreadable), bad_input_data
// (unsupported format, malformed file, a non-orientable surface, or a failed validation check such
// as an edge with three faces; the message names the offending element).
LoadResult load_mesh(const std::string& path, const LoadOptions& options = {});

}  // namespace rsp::stages
