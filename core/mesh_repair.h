// Repairs of real-world inputs that do not change the surface (issue #9): welding of duplicate
// vertices on open edges (triangle soups), consistent orientation by BFS flips, and splitting of
// non-manifold vertices where sheets touch at a single point; plus connected components.
// Each repair needs indices in range, no face repeating a vertex, no edge with more than two faces
// and no duplicate faces; when that does not hold it does nothing (skipped = true) and
// core::validate_mesh names the problem afterwards.
#pragma once
#include <string>
#include <vector>

#include "core/mesh.h"

namespace rsp::core {

struct WeldReport {
  int vertices_merged = 0;   // vertices merged into an earlier vertex
  int faces_collapsed = 0;   // faces removed because two of their corners merged
  double tolerance = 0.0;    // absolute distance used (relative * bbox diagonal)
};

// Merges vertices that lie on open edges (edges used by one face) and are closer than
// relative * (bounding-box diagonal); the lowest id survives, ids stay in first-seen order.
// Vertices of closed regions are never merged (two closed parts touching stay separate).
WeldReport weld_open_edge_vertices(Mesh& mesh, double relative);

// Removes faces that repeat a vertex (an STL facet whose corners were welded); returns the count.
int remove_collapsed_faces(Mesh& mesh);

struct OrientReport {
  bool skipped = false;       // preconditions failed (validate_mesh reports the problem)
  int faces_flipped = 0;      // faces whose corner order was reversed
  int components_changed = 0; // components in which some face was flipped
};

// Makes the orientation consistent in every connected component by a BFS over interior edges;
// the orientation shared by most faces of a component is kept. Throws Error(bad_input_data) when a
// component is not orientable (Moebius strip, Klein bottle), naming the component and an edge.
OrientReport orient_consistently(Mesh& mesh);

struct SplitReport {
  bool skipped = false;
  int vertices_split = 0;             // non-manifold vertices that were split
  int vertices_added = 0;             // new vertex ids (appended after the existing ones)
  std::vector<int> split_vertex_ids;  // ids of the split vertices (input numbering), ascending
};

// Gives each fan of faces around a vertex its own vertex (the fan holding the vertex's lowest
// corner keeps the id; the others get copies at the same position, appended at the end). Needs a
// consistent orientation (call orient_consistently first). The surface is unchanged.
SplitReport split_nonmanifold_vertices(Mesh& mesh);

// Connected components over shared edges: component id per face (numbered by lowest face id).
std::vector<int> face_components(const Mesh& mesh, int* num_components = nullptr);

}  // namespace rsp::core
