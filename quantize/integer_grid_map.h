// The integer-grid map (IGM): output of `quantize`, input of `extract`
// (design/QUANTIZE_EXTRACT.md sections 2.4, 2.14, 4.3). Per-face charts: every corner has its own uv;
// across each edge a transition maps the chart of face(h0) to the chart of face(h1).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/mesh.h"

namespace rsp::quantize {

// uv' = i^rotation * uv + translation (complex multiplication by i = ccw quarter turn).
struct GridTransition {
  int rotation = 0;                // 0..3 quarter turns
  std::int64_t tu = 0, tv = 0;     // integer translation
};

struct IntegerGridMap {
  core::Mesh mesh;                             // triangles the map lives on, 3D positions (user units)
  std::vector<Eigen::Vector2d> corner_uv;      // #H = 3 #F: uv of corner 3f+c (vertex triangles(f,c)) in
                                               // the chart of face f; grid points are integer uv
  std::vector<GridTransition> edge_transition; // #E (HalfedgeMesh edge ids): chart(face(h0)) -> chart(face(h1));
                                               // identity on boundary edges
  std::vector<char> edge_feature;              // #E: feature/boundary edges; lie on integer iso-lines
  std::vector<int> vertex_index_quarters;      // #V: 4 x cone index (interior valence = 4 - this)
};

}  // namespace rsp::quantize
