// Bad-input mesh files for tests (core validation tests and the CLI tests reuse them).
// Each case is a small OBJ (or OFF / other file) written into a caller-chosen directory, with the
// error code that reading + validating it must produce and fragments the message must contain.
// Vertex/face ids in the fragments are 0-based (the convention of core/validate.h).
#pragma once
#include <string>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"

namespace rsp::testing {

enum class BadMeshKind {
  missing_file,              // path that does not exist                 -> missing_input
  unknown_extension,         // valid OBJ content saved as .xyz          -> bad_input_data
  truncated_off,             // OFF header declares 8 faces, 5 present   -> bad_input_data
  empty,                     // OBJ with vertices and no faces
  index_out_of_range,        // face 7 references vertex 98 of 6
  repeated_vertex,           // face 3 is (3, 0, 0)
  non_finite,                // vertex 4 is (nan, 0, 1)
  degenerate,                // faces 8 and 9 are collinear (zero area)
  duplicate_face,            // face 8 repeats face 2 with reversed orientation
  non_manifold_edge,         // edge (0, 2) shared by faces 0, 4, 8
  inconsistent_orientation,  // face 5 flipped: faces 1 and 5 both traverse 2 -> 1
  non_manifold_vertex,       // two octahedra glued at vertex 0 only
  multiple_components,       // two disjoint octahedra (8 + 8 faces)
  non_orientable,            // Moebius strip, 8 quads split in two (16 faces)
};

struct BadMeshCase {
  BadMeshKind kind;
  std::string name;                          // e.g. "non_manifold_edge" (usable in test names)
  std::string path;                          // file written (for missing_file: a path that does not exist)
  core::ErrorCode code;                      // expected error code of read_mesh + validate_mesh / load_mesh
  std::vector<std::string> message_fragments;// substrings the error message must contain
};

// The Moebius strip of BadMeshKind::non_orientable: 8 quads across a twisted band, each split in two
// (t_i = 2i, b_i = 2i + 1; the last quad is glued twisted, so faces 0 and 15 both traverse 0 -> 1).
core::Mesh moebius_strip_mesh();

// Short name of a kind, e.g. "non_manifold_edge" (same as BadMeshCase::name; no file is written).
const char* bad_mesh_kind_name(BadMeshKind kind);

// The kinds the `load` stage rejects (its default repairs do not apply), in declaration order:
// every kind except inconsistent_orientation, non_manifold_vertex and multiple_components.
std::vector<BadMeshKind> all_bad_mesh_kinds();
// The kinds core::validate_mesh rejects but `load` repairs or accepts by default (issue #9):
// inconsistent_orientation (faces flipped), non_manifold_vertex (split), multiple_components.
std::vector<BadMeshKind> repaired_mesh_kinds();
// Every kind (core::validate_mesh rejects each of them with the case's code and fragments).
std::vector<BadMeshKind> validate_rejected_kinds();

// Writes the file for `kind` into the existing directory `dir` and returns the case description.
BadMeshCase write_bad_mesh(BadMeshKind kind, const std::string& dir);

// The valid closed octahedron (V=6, F=8, genus 0) the bad cases are derived from, as OBJ text.
std::string octahedron_obj_text();

}  // namespace rsp::testing
