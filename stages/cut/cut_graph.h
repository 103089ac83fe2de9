// Stage `cut`: cut a surface to a topological disk through every cone (RSP_MATH 6.2,
// QUANTIZE_EXTRACT 4.1-4.2, 6.1).
//  1. dual BFS spanning tree over faces that never crosses a jump edge (k_e != 0) or a boundary edge;
//  2. cut = interior edges not crossed by the tree (contains every jump edge and the 2g loops);
//  3. prune: repeatedly remove cut edges at cut-degree-1 vertices that are neither cones nor on the
//     boundary (such an edge always has k_e = 0, RSP_MATH 3.4 holonomy; jump edges are never pruned);
//  4. arcs between nodes (cones, cut-degree != 2, boundary vertices), each with one chart rotation;
//  5. vertex copies per corner: walk each ring ccw and start a new copy after every cut edge.
#pragma once
#include <string>
#include <vector>

#include "core/halfedge.h"
#include "core/mesh.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

struct CutOptions {
  int seed_face = 0;   // root of the dual BFS tree
  bool prune = true;   // remove dangling branches at regular interior vertices (step 3)
};

// A maximal chain of cut edges between two nodes (or a closed loop through one node).
struct CutArc {
  std::vector<int> vertices;    // node_begin, ..., node_end (closed loop: first == last)
  std::vector<int> halfedges;   // per arc edge, the halfedge running along the arc (from -> to)
  int jump = 0;                 // quarter turns of the frame labelling from face(halfedges[i]) to its
                                // twin, in 0..3, the same for every edge of the arc
};

struct CutGraph {
  std::vector<char> edge_cut;         // #E: 1 for interior edges on the cut (boundary edges: 0)
  std::vector<int> vertex_cut_degree; // #V: number of incident cut edges
  std::vector<char> vertex_is_node;   // #V: cone, boundary vertex on the cut, or cut degree != 2
  std::vector<int> corner_copy;       // #H (= 3 #F): vertex copy of each corner in the cut mesh
  std::vector<int> copy_vertex;       // #copies: original vertex of each copy
  std::vector<int> halfedge_jump;     // #H: frame quarter turns face(h) -> face(twin h) in 0..3
                                      //     (0 on non-cut edges and on the boundary); the uv chart
                                      //     of the twin side is the chart of h's side rotated by
                                      //     R(-jump pi/2) (RSP_MATH 6.3)
  std::vector<CutArc> arcs;
  std::vector<int> edge_arc;          // #E: arc id of a cut edge, -1 otherwise
  int num_cut_edges = 0;
  int num_pruned_edges = 0;
  int num_copies() const { return static_cast<int>(copy_vertex.size()); }
};

// field: reference frame (edge_jump, cones, boundary_cones are used). Throws Error(bad_input_data)
// when the jump edges disconnect the dual graph (field not BFS-labelled) or the mesh has more than
// one component, Error(internal) when a pruned edge carries a jump.
CutGraph build_cut_graph(const core::HalfedgeMesh& topology, const FrameField& field,
                         const CutOptions& options = {});

// Invariants of a cut (QUANTIZE_EXTRACT 8.1). ok() when the cut mesh is a disk through all cones.
struct CutCheck {
  int cut_mesh_vertices = 0, cut_mesh_edges = 0, cut_mesh_faces = 0;
  int euler_characteristic = 0;     // of the cut mesh; 1 for a disk
  int boundary_loops = 0;           // of the cut mesh; 1 for a disk
  int cones_off_cut = 0;            // interior cones with no incident cut edge
  int dangling_leaves = 0;          // cut-degree-1 vertices that are neither cones nor boundary
  int cut_edges_not_split = 0;      // cut edges whose two sides share both copies (not two disk edges)
  int non_manifold_copies = 0;      // copies whose corners are not one contiguous fan
  int jump_edges_not_cut = 0;       // interior edges with k_e != 0 that are not cut
  int cycle_rank = 0;               // E - V + components of the cut graph (2g for closed genus g)
  std::vector<int> offending_vertices;  // first few vertices violating a check
  bool ok() const {
    return euler_characteristic == 1 && boundary_loops == 1 && cones_off_cut == 0 &&
           dangling_leaves == 0 && cut_edges_not_split == 0 && non_manifold_copies == 0 &&
           jump_edges_not_cut == 0;
  }
  std::string summary() const;
};

CutCheck check_cut_graph(const core::HalfedgeMesh& topology, const FrameField& field, const CutGraph& cut);

// OBJ with the mesh (v / f) and one `l` line per cut arc (1-based vertex ids), for inspection.
// Throws Error(io) when the file cannot be written.
void write_cut_obj(const std::string& path, const core::Mesh& mesh, const CutGraph& cut);

}  // namespace rsp::stages
