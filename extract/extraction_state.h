// Internal data of the extraction (design/QUANTIZE_EXTRACT.md 2.14); not part of the public API.
#pragma once
#include <string>
#include <vector>

#include "core/halfedge.h"
#include "extract/extract_quads.h"
#include "extract/sanitize.h"
#include "extract/transition_ops.h"

namespace rsp::extract::detail {

enum class GridVertexType { on_face, on_edge, on_vertex };

enum class TraceSignal { none = 0, ok, boundary, degenerate, mismatch, step_limit };

// One outgoing grid edge of a grid vertex, in the chart of face `chart`.
struct LocalEdge {
  int chart = -1;        // face whose chart holds `from` and `dir`
  int corner = -1;       // on_vertex: the corner (outgoing halfedge) whose sector holds the direction
  IVec2 from;            // grid point in the chart
  int dir = 0;           // 0..3 = +u, +v, -u, -v in the chart
  int canon_dir = 0;     // on_face: dir; on_edge: dir in chart(face(h0)); on_vertex: dir
  int side = 1;          // symbolic perturbation side of the path: +1 left, -1 right
  // Result of tracing:
  TraceSignal signal = TraceSignal::none;
  int target = -1;       // grid vertex
  int target_edge = -1;  // index of the reverse local edge at the target
  bool feature = false;  // the grid edge runs along feature/boundary mesh edges
  bool used = false;     // consumed by a face walk
  std::string message;   // why tracing failed
};

struct GridVertex {
  GridVertexType type = GridVertexType::on_face;
  int simplex = -1;        // face, edge or mesh vertex id
  IVec2 uv;                // in the canonical chart (face; face(h0) of the edge; first ring corner)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool boundary = false;   // the local edges have an exterior gap between the last and the first
  int expected_valence = -1;  // on_vertex: 4 - q inside, 3 - q on the boundary (q = index quarters); else -1
  std::vector<LocalEdge> edges;  // ccw
};

// A grid point found on mesh edge `edge` (uv in the chart of face(edge_h0(edge))). Either an edge
// grid vertex `gv` (rot: quarter turns from that chart to the grid vertex's canonical chart), or
// the grid vertex of mesh vertex `vertex` (the point is on the edge line of a degenerate uv
// triangle through that vertex; rot: quarter turns from the edge chart to the chart of face(corner),
// `corner` being the vertex's corner in that degenerate triangle).
struct EdgeAlias {
  int gv = -1, vertex = -1, corner = -1;
  IVec2 uv;
  int rot = 0;
};

struct ExtractionState {
  const quantize::IntegerGridMap* igm = nullptr;
  core::HalfedgeMesh topo;
  SanitizedMap map;
  std::vector<GridVertex> gv;
  std::vector<std::vector<int>> face_gv;          // grid vertex ids owned by each face
  std::vector<std::vector<EdgeAlias>> edge_gv;     // grid points on each edge (several edges share one
                                                   // grid vertex through degenerate uv triangles)
  std::vector<int> vertex_gv;                      // grid vertex on each mesh vertex or -1
  ExtractReport* report = nullptr;

  const Eigen::Vector2d& uv(int h) const { return map.corner_uv[h]; }
  bool is_feature_edge(int e) const {
    return topo.is_boundary_edge(e) || (!igm->edge_feature.empty() && igm->edge_feature[e] != 0);
  }
  GridTransition across(int h) const { return transition_across(*igm, topo, h); }
};

// Finds the local edge of vertex grid vertex g that leaves through corner hc (any face at the
// vertex) in direction r (chart of face(hc)), r lying in the closed sector of hc: a direction on a
// sector edge may be owned by the neighbouring corner, and directions along degenerate sectors by
// the nearest positive one. Returns -1 if there is none.
int match_vertex_direction(const ExtractionState& s, int g, int hc, int r);

// Grid vertices with ownership and their ccw local edges (2.6, 2.7). Appends problems to errors.
void generate_grid_vertices(ExtractionState& s, bool allow_folds, std::vector<std::string>& errors);
// Traces every local edge (2.8) and checks the symmetry of the connections.
void trace_all(ExtractionState& s, int max_steps, std::vector<std::string>& errors);

}  // namespace rsp::extract::detail
