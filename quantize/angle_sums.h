// uv angle sums per vertex (QUANTIZE_EXTRACT.md 6.2 tests, 8.1): a fold-free map of a cone of
// index q/4 has the sum (4 - q) pi/2 at an interior vertex and (2 - q) pi/2 on the boundary. The
// signed corner angles at v add up to 2 pi x (winding of v's link around v) + the holonomy angle,
// so with N folded triangles the deviations from those values add up to -2 pi N (Gauss-Bonnet):
// before untangling only the vertices of folded triangles may deviate, after it none.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/halfedge.h"

namespace rsp::quantize {

// Sum of the signed corner angles (atan2, in (-pi, pi]) at every vertex; corner 3f+c of face f is
// vertex topo.from(3f+c) and has uv corner_uv[3f+c] (per-face charts: angles are chart-invariant).
std::vector<double> vertex_angle_sums(const core::HalfedgeMesh& topo, const std::vector<Eigen::Vector2d>& corner_uv);

// (4 - q) pi/2 (interior) or (2 - q) pi/2 (boundary); q = vertex_index_quarters[v].
double expected_angle_sum(const core::HalfedgeMesh& topo, const std::vector<int>& vertex_index_quarters, int v);

struct AngleSumCensus {
  std::vector<int> bad_vertices;       // |sum - expected| > pi/4, isolated vertices skipped
  std::vector<int> deviation_turns;    // per bad vertex: round((sum - expected) / 2 pi)
  int bad_away_from_folds = 0;         // bad vertices none of whose faces is non-positive (exact)
  int num_non_positive_faces = 0;
  double max_abs_deviation = 0.0;      // over all vertices, radians
};

AngleSumCensus angle_sum_census(const core::HalfedgeMesh& topo, const std::vector<Eigen::Vector2d>& corner_uv,
                                const std::vector<int>& vertex_index_quarters);

}  // namespace rsp::quantize
