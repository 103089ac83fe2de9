// Reading (OBJ, OFF, PLY ascii/binary, STL ascii/binary) and writing (OBJ, PLY) of triangle meshes.
// Owner: core mesh I/O. Errors: Error(missing_input) for a missing/unreadable file,
// Error(bad_input_data) for an unsupported extension or content that cannot become a triangle mesh.
//
// The readers are plain parsers, not OpenMesh's: OpenMesh 9 stores coordinates as float (a double
// PLY loses precision) and, when a face cannot be added (non-manifold edge/vertex), either drops it
// or silently duplicates its vertices. Here every polygon of the file reaches the index arrays
// unchanged (fan-triangulated when it has more than 3 vertices), so validate_mesh can name the
// exact non-manifold edge or vertex with the file's own (0-based) vertex ids.
#pragma once
#include <string>
#include <vector>

#include "core/mesh.h"

namespace rsp::core {

struct ReadOptions {
  double stl_weld_relative = 1e-7;  // STL corners closer than this * bbox diagonal become one vertex
};

struct ReadReport {
  std::string format;            // "obj", "off", "ply", "stl"
  int faces_in_file = 0;         // faces declared/listed by the file (header count or face records)
  int faces_read = 0;            // faces (polygons) parsed completely; always == faces_in_file on success
  int polygons_triangulated = 0; // non-triangle faces fan-triangulated
  int vertices_welded = 0;       // STL corner vertices merged into an earlier vertex (3F - V for a clean STL)
  std::vector<std::string> warnings;
};

// Reads a mesh; never silently drops faces: if fewer faces can be parsed than the file declares
// (truncated or malformed file), throws Error(bad_input_data) naming both counts.
// Vertex ids are the file's vertex order (0-based); STL vertices are numbered in first-seen order.
Mesh read_mesh(const std::string& path, ReadReport* report = nullptr,
               const ReadOptions& options = {});

// Writes OBJ (v / f lines, %.17g so doubles round-trip exactly, deterministic formatting).
// Throws Error(io) when the file cannot be written.
void write_obj(const std::string& path, const Mesh& mesh);
// Writes binary little-endian PLY (double x y z; uchar-int vertex_indices). Throws Error(io).
void write_ply(const std::string& path, const Mesh& mesh);

}  // namespace rsp::core
