// Validation of an indexed triangle mesh with specific, user-facing errors.
// Owner: core mesh I/O. Every failed check throws Error(bad_input_data) whose message names the
// check and the first offending element (vertex / face / edge ids, counts).
#pragma once
#include <string>
#include <vector>

#include "core/mesh.h"

namespace rsp::core {

struct ValidationOptions {
  bool allow_multiple_components = false;  // multiple components are rejected unless set
  double degenerate_area_relative = 1e-12; // face area below this * (bbox diagonal)^2 is degenerate
  bool remove_unreferenced_vertices = true;// drop vertices no face uses (reported)
};

struct ValidationReport {
  int num_vertices = 0;
  int num_faces = 0;
  int num_edges = 0;
  int num_boundary_loops = 0;
  int num_components = 0;
  int euler_characteristic = 0;
  int genus = 0;
  int unreferenced_vertices_removed = 0;
  std::vector<std::string> warnings;
};

// Checks: empty mesh, non-finite coordinates, out-of-range indices, repeated vertex in a face,
// degenerate (zero-area) triangles, duplicate faces, non-manifold edges and vertices, inconsistent
// orientation, multiple components. May remove unreferenced vertices (mesh is modified then).
ValidationReport validate_mesh(Mesh& mesh, const ValidationOptions& options = {});

}  // namespace rsp::core
