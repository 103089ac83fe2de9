// The output artifact of `extract`: a pure quad mesh, its writers and its topology check
// (design/QUANTIZE_EXTRACT.md 8.1 "Output quad mesh").
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace rsp::extract {

struct QuadMesh {
  core::MatX3d vertices;                        // #V by 3 positions (user units of the input)
  std::vector<std::array<int, 4>> quads;        // #Q, ccw about the outward normal
  std::vector<std::array<int, 2>> feature_edges;  // quad edges lying on input feature/boundary curves
  std::vector<int> vertex_source;               // #V: input vertex a quad vertex sits on, or -1 (a cone
                                                // vertex moved by relax_collapsed.h still names its cone)

  int num_vertices() const { return static_cast<int>(vertices.rows()); }
  int num_quads() const { return static_cast<int>(quads.size()); }
};

// Topology of a polygon mesh given as faces (any sizes): the checks of 8.1.
struct QuadMeshCheck {
  int num_vertices = 0;          // vertices used by faces
  int num_edges = 0;
  int num_faces = 0;
  int num_non_quads = 0;         // faces with != 4 vertices
  int num_repeated_vertex = 0;   // faces that repeat a vertex
  int num_non_manifold_edges = 0;  // undirected edges with > 2 faces
  int num_orientation_conflicts = 0;  // directed edges used twice
  int num_non_manifold_vertices = 0;  // vertices whose faces form more than one fan
  int num_isolated_vertices = 0;
  int num_duplicate_faces = 0;
  int num_boundary_loops = 0;
  int euler_characteristic = 0;  // V - E + F over used vertices
  std::vector<int> valence;      // #V: number of incident edges
  std::vector<char> on_boundary; // #V
  bool is_valid_quad_mesh() const {
    return num_non_quads == 0 && num_repeated_vertex == 0 && num_non_manifold_edges == 0 &&
           num_orientation_conflicts == 0 && num_non_manifold_vertices == 0 && num_duplicate_faces == 0;
  }
  std::string summary() const;   // one line, names every failed count
};

// Boundary loops of a polygon mesh as vertex cycles (directed edges without a reverse, chained;
// at a vertex with several outgoing boundary edges the first is taken).
std::vector<std::vector<int>> boundary_vertex_loops(const std::vector<std::vector<int>>& faces);

QuadMeshCheck check_polygon_mesh(int num_vertices, const std::vector<std::vector<int>>& faces);
QuadMeshCheck check_quad_mesh(const QuadMesh& mesh);

// OBJ: v lines, f lines (1-based), feature edges as l lines; %.17g. Throws Error(io).
void write_quad_obj(const std::string& path, const QuadMesh& mesh);
// Binary little-endian PLY with double x y z and uchar-int vertex_indices. Throws Error(io).
void write_quad_ply(const std::string& path, const QuadMesh& mesh);
// Polygon OBJ (used for the partial mesh of a failed extraction).
void write_polygon_obj(const std::string& path, const core::MatX3d& vertices,
                       const std::vector<std::vector<int>>& faces);

}  // namespace rsp::extract
