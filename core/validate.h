// Validation of an indexed triangle mesh with specific, user-facing errors.
// Owner: core mesh I/O. Every failed check throws Error(bad_input_data) whose message names the
// check and the first offending element (0-based vertex / face ids as in the input arrays, i.e. the
// file's order; OBJ users add 1) and how many elements fail the same check. Checks run in the order
// listed below; the first failing check throws.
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
  int num_vertices = 0;           // vertices used by faces (after removal: mesh.num_vertices())
  int num_faces = 0;
  int num_edges = 0;
  int num_boundary_loops = 0;
  int num_components = 0;
  int euler_characteristic = 0;
  int genus = 0;                  // summed over components: (2 - chi_c - boundary_loops_c) / 2 each
  int unreferenced_vertices_removed = 0;
  std::vector<std::string> warnings;
};

// Checks, in this order: empty mesh, out-of-range indices, repeated vertex in a face, non-finite
// coordinates (of used vertices), degenerate (zero-area) triangles, duplicate faces, non-manifold
// edges, inconsistent orientation, non-manifold vertices, multiple components. Then removes
// unreferenced vertices (mesh is modified; the others keep their relative order).
ValidationReport validate_mesh(Mesh& mesh, const ValidationOptions& options = {});

}  // namespace rsp::core
