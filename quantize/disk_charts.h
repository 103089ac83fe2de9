// Re-expression of a seamless map in charts glued along a dual spanning tree, so that only the
// cut edges carry a non-identity transition, and the disk vertices (corner classes glued across
// non-cut edges). QUANTIZE_EXTRACT.md 3.5 step 1 (chart rotation along the BFS) and 4.2.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/halfedge.h"
#include "quantize/seamless_map.h"

namespace rsp::quantize {

struct DiskCharts {
  std::vector<Eigen::Vector2d> corner_uv;  // #H: input uv re-expressed in the glued charts
  std::vector<int> edge_rotation;          // #E: quarter turns face(h0) -> face(h1) in those charts
  std::vector<char> edge_cut;              // #E: interior edge whose transition is not the identity
  std::vector<int> corner_disk_vertex;     // #H: disk vertex of each corner
  int num_disk_vertices = 0;
  int num_cut_edges = 0;
  double max_seam_residual = 0.0;          // input: max over interior edges of the mismatch between
                                           // the translations read at the two endpoints
  double uv_extent = 0.0;                  // max |coordinate| of the glued corner uvs
};

// Throws Error(bad_input_data) on size mismatches or non-finite uv.
DiskCharts build_disk_charts(const SeamlessMap& map, const core::HalfedgeMesh& topo);

// Translation of interior edge e read at its first endpoint: uv1(a) - i^r uv0(a).
Eigen::Vector2d edge_translation(const core::HalfedgeMesh& topo, const std::vector<Eigen::Vector2d>& uv,
                                 int e, int rotation, Eigen::Vector2d* at_second_endpoint = nullptr);

}  // namespace rsp::quantize
