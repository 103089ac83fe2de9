// Compact, immutable halfedge connectivity for numerics (design/RSP_MATH.md section 2).
//   halfedge h = 3f + c runs from corner c of face f to corner c+1; the opposite corner is c+2.
//   corner id == id of its outgoing halfedge (3f + c), at vertex triangles(f, c).
//   twin(h) = -1 on the boundary. Edge e has a first halfedge h0(e) defining its orientation
//   and h1(e) = twin(h0(e)) (or -1). For boundary edges h0 is the interior halfedge.
//   Vertex corner rings are ccw about the outward normal; for a boundary vertex the ring
//   starts at the most-clockwise corner (the one whose outgoing halfedge has no twin).
// Construction throws Error(bad_input_data) on non-manifold edges or vertices and on
// inconsistently oriented neighbours, naming the offending vertex or edge.
#pragma once
#include <vector>

#include "core/mesh.h"

namespace rsp::core {

class HalfedgeMesh {
 public:
  HalfedgeMesh() = default;
  HalfedgeMesh(const MatX3i& triangles, int num_vertices);

  int num_vertices() const { return num_vertices_; }
  int num_faces() const { return num_faces_; }
  int num_halfedges() const { return 3 * num_faces_; }
  int num_edges() const { return static_cast<int>(edge_h0_.size()); }

  static int face(int h) { return h / 3; }
  static int corner(int h) { return h % 3; }
  static int next(int h) { return 3 * (h / 3) + (h % 3 + 1) % 3; }
  static int prev(int h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }
  static int halfedge(int f, int c) { return 3 * f + c; }

  int from(int h) const { return tail_[h]; }                 // vertex at the start of h
  int to(int h) const { return tail_[next(h)]; }             // vertex at the end of h
  int opposite_vertex(int h) const { return tail_[prev(h)]; }
  int twin(int h) const { return twin_[h]; }
  int edge(int h) const { return edge_of_[h]; }
  int edge_h0(int e) const { return edge_h0_[e]; }
  int edge_h1(int e) const { return twin_[edge_h0_[e]]; }
  bool is_boundary_edge(int e) const { return twin_[edge_h0_[e]] < 0; }
  bool is_boundary_halfedge(int h) const { return twin_[h] < 0; }
  // +1 if h is the first halfedge of its edge, -1 otherwise (orientation sign of RSP_MATH 3.2).
  int edge_sign(int h) const { return edge_h0_[edge_of_[h]] == h ? 1 : -1; }

  // Corners around vertex v in ccw order (corner ids = outgoing halfedges).
  const int* vertex_corners_begin(int v) const { return ring_corners_.data() + ring_offset_[v]; }
  const int* vertex_corners_end(int v) const { return ring_corners_.data() + ring_offset_[v + 1]; }
  int vertex_degree_faces(int v) const { return ring_offset_[v + 1] - ring_offset_[v]; }
  std::vector<int> vertex_corners(int v) const {
    return std::vector<int>(vertex_corners_begin(v), vertex_corners_end(v));
  }
  bool is_boundary_vertex(int v) const { return vertex_on_boundary_[v] != 0; }
  bool is_isolated_vertex(int v) const { return ring_offset_[v + 1] == ring_offset_[v]; }

  // Boundary loops as ordered lists of boundary halfedges (each with twin == -1).
  const std::vector<std::vector<int>>& boundary_loops() const { return boundary_loops_; }
  int num_boundary_loops() const { return static_cast<int>(boundary_loops_.size()); }

  // Connected components over faces (shared edges): component id per face.
  const std::vector<int>& face_component() const { return face_component_; }
  int num_components() const { return num_components_; }

  // Euler characteristic V - E + F counting only vertices used by faces.
  int euler_characteristic() const;
  // Genus of a single connected component: (2 - chi - #boundary loops) / 2.
  int genus() const;

  const MatX3i& triangles() const { return triangles_; }

 private:
  int num_vertices_ = 0;
  int num_faces_ = 0;
  MatX3i triangles_;
  std::vector<int> tail_;      // per halfedge
  std::vector<int> twin_;      // per halfedge
  std::vector<int> edge_of_;   // per halfedge
  std::vector<int> edge_h0_;   // per edge
  std::vector<int> ring_offset_;   // CSR offsets, size #V + 1
  std::vector<int> ring_corners_;  // ccw corners per vertex
  std::vector<char> vertex_on_boundary_;
  std::vector<std::vector<int>> boundary_loops_;
  std::vector<int> face_component_;
  int num_components_ = 0;
};

}  // namespace rsp::core
