// Close cone pairs whose relative offsets the rounding fixes before the cones themselves (issue 5,
// 1k targets: two cones a unit or two apart rounded independently move up to one unit relative to
// each other and the triangles between them fold or swap windings; rounding the difference first
// keeps it within half a unit per coordinate of the continuous one, the relative-vector view of the
// integer edge vectors of Coudert-Osmont et al. 2024, QUANTIZE_EXTRACT.md 3.5 step 3).
#pragma once
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "core/halfedge.h"

namespace rsp::quantize {

// Pairs (da, db), da < db, of disk vertices of two different cones in one disk chart (reached from
// each other across non-cut edges through faces with a corner within max_distance) whose positions
// in x (2 entries per disk vertex: u, v) differ by less than max_distance in both coordinates.
// corner_disk_vertex: #H; vertex_index_quarters: #V (cones: != 0); edge_cut: #E.
// forest: only the pairs of a minimum spanning forest of the cone vertices (Kruskal by distance,
// one pair per two mesh vertices): fixed offsets along a cycle of charts could force a cone off the
// integers (holonomy, QUANTIZE_EXTRACT.md 2.5; spot 1k: coordinates forced to thirds).
std::vector<std::pair<int, int>> close_cone_pairs(const core::HalfedgeMesh& topo, const std::vector<char>& edge_cut,
                                                  const std::vector<int>& corner_disk_vertex,
                                                  const std::vector<int>& vertex_index_quarters,
                                                  const Eigen::VectorXd& x, double max_distance, bool forest = false);

}  // namespace rsp::quantize
