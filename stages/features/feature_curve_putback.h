// Put-back of remeshed curve vertices onto the input's constraint polylines (feature_remesh.h, issue 8).
// Internal to feature_remesh.cpp (CGAL types). CGAL's relaxation moves a constrained vertex along its
// current (remeshed) polyline and its surface projection skips constrained vertices, so on a curved
// crease or boundary the vertices drift off the input curve (chords cut inside: 1.3% of the radius on a
// sliver cylinder). The put-back restores finely sampled curves (ABC CAD parts: every input curve turns
// by less than 5 deg per vertex). On a coarse input polygon (MAMBO M4 / M5: hundreds of curve vertices
// turning by 10-30 deg, spaced about one target edge apart) the relaxed chords are as good a sampling of
// the curve as the polygon, and projecting onto the polygon's straight pieces concentrates its turning at
// single remeshed vertices (M5: 57 -> 66 curves, 32 -> 44 corners, 12 wedge splits; rsp then failed), so
// vertices near such kinks stay where CGAL put them. Each remeshed chain (a constrained polyline between
// nodes: fixed vertices or vertices of constrained valence != 2) is matched to the input chain it
// resamples (same end nodes; else the nearest), and a vertex is projected onto its own chain.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <vector>

namespace rsp::stages::detail {

using PutbackKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using PutbackMesh = CGAL::Surface_mesh<PutbackKernel::Point_3>;

// The input's constraint chains, recorded before remeshing.
struct InputChains {
  std::vector<std::vector<PutbackKernel::Point_3>> points;  // polyline of each chain (closed: first == last)
  std::vector<std::vector<int>> nodes;                      // input vertex ids of its two end nodes ({} for a loop)
  std::vector<PutbackKernel::Segment_3> segments;           // every constrained edge, in the order given
  std::vector<int> segment_chain;                           // chain of each segment
  std::vector<int> segment_index;                           // its first point's index in the chain
  std::vector<std::vector<double>> turn_deg;                // turn of the chain at each point (0 at end nodes)
};

// Chains of the constrained edges of sm (`constrained` lists them: the segments' order). input_id: the
// "v:input_id" property (input vertex id, -1 for vertices the remesher created).
InputChains record_input_chains(const PutbackMesh& sm, const std::vector<PutbackMesh::Edge_index>& constrained,
                                const PutbackMesh::Property_map<PutbackMesh::Edge_index, bool>& is_constrained,
                                const PutbackMesh::Property_map<PutbackMesh::Vertex_index, bool>& is_fixed,
                                const PutbackMesh::Property_map<PutbackMesh::Vertex_index, int>& input_id);

struct PutbackCounts {
  int off_curves = 0;        // not put back: a move above max_move or a flipped face would have been needed
  int on_coarse_curves = 0;  // not put back: the input curve turns by more than max_turn_deg nearby
};

// Moves every non-node vertex of each remeshed chain onto the nearest point of its matched input chain
// (the nearest point of all chains when that lies on its own one: bit-identical to a plain nearest-segment
// projection then), unless the input chain turns by more than max_turn_deg at the end points of the
// nearest segment or their chain neighbours (a coarse polygon: its straight pieces would concentrate its
// turning at single remeshed vertices: new corners and thin triangles), or the move exceeds max_move, or
// one of its faces would flip. Fixed vertices and nodes are not moved.
PutbackCounts put_back_onto_input_chains(PutbackMesh& sm,
                                         const PutbackMesh::Property_map<PutbackMesh::Edge_index, bool>& is_constrained,
                                         const PutbackMesh::Property_map<PutbackMesh::Vertex_index, bool>& is_fixed,
                                         const PutbackMesh::Property_map<PutbackMesh::Vertex_index, int>& input_id,
                                         const InputChains& chains, double max_move, double max_turn_deg);

}  // namespace rsp::stages::detail
