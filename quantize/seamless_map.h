// Input of `quantize`: an exactly seamless, feature-aligned map with per-face charts
// (design/QUANTIZE_EXTRACT.md 6.0, 6.2). Produced from the `integrate` artifact by an adapter.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/mesh.h"

namespace rsp::quantize {

// Across edge e (HalfedgeMesh ids) the chart of face(h0(e)) maps to the chart of face(h1(e)) by
// uv' = i^edge_rotation[e] * uv + t with a real translation t (derived from corner_uv, not stored).
struct SeamlessMap {
  core::Mesh mesh;                          // 3D positions; target_edge_length is in these units
  std::vector<Eigen::Vector2d> corner_uv;   // #H = 3 #F: uv of corner 3f+c (vertex triangles(f,c))
                                            // in the chart of face f
  std::vector<int> edge_rotation;           // #E: quarter turns chart(face(h0)) -> chart(face(h1));
                                            // 0 on boundary edges
  std::vector<char> edge_feature;           // #E: feature edges (boundary edges are always aligned,
                                            // flagged or not); each lies on a u- or v-iso-line
  std::vector<int> vertex_index_quarters;   // #V: 4 x cone index (FrameField::vertex_index); interior
                                            // uv angle sum = (4 - q) pi/2, boundary = (2 - q) pi/2
};

}  // namespace rsp::quantize
