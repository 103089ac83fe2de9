// Cross field with prescribed cones by a trivial connection (Crane, Desbrun & Schroeder 2010).
// Unknowns: one rotation x_e per interior edge added to the Levi-Civita transport T_e (f0 -> f1).
// Constraints (one row per independent dual cycle, coefficients +-1 in the ccw crossing sense of
// RSP_MATH 3.4, i.e. + when h0 lies in the face before the crossing):
//   * every interior vertex i:  sum x_e = 2 pi k_i / 4 - K_i   (K_i = angle defect), so the
//     index (K_i + sum +-omega0) / 2 pi of reference_frame.h is exactly k_i / 4 as long as every
//     |x_e| < pi/4; on a closed mesh one vertex row is dropped (implied by Poincare-Hopf);
//   * every generator of the dual cycle space left after the vertex cycles (2g homology
//     generators, plus b - 1 cycles around boundary loops): the holonomy of T + x is the multiple
//     of pi/2 nearest to the holonomy of T + x_v, where x_v is the minimal solution of the vertex
//     rows alone (the smallest change that makes the transport consistent for a cross field).
// Boundary vertices carry no constraint (their index is whatever the field gives there).
// x = argmin ||x||^2 subject to C x = b, i.e. x = C^T (C C^T)^{-1} b (one sparse SPD solve per phase).
// The field is then built by transporting one cross from the seed face along a dual BFS tree.
// Generators come from a tree-cotree decomposition: dual BFS tree, then a primal spanning forest
// of the remaining edges with all boundary vertices merged into one node; each edge left over
// closes one generator cycle through the dual tree.
#pragma once
#include <array>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"

namespace rsp::stages {

struct TrivialConnectionReport {
  int num_vertex_rows = 0;        // interior vertex constraints used
  int num_generator_rows = 0;     // 2g + (b - 1 if b > 0)
  double adjustment_norm = 0.0;   // ||x||_2
  double max_adjustment = 0.0;    // max |x_e| (below pi/4 for the cones to be matched exactly)
  double max_mismatch = 0.0;      // max over non-tree edges of |transport mismatch mod pi/2| (round-off)
};

// cones: (vertex id, k) pairs for index k/4; vertices not listed get index 0. Throws
// Error(bad_config) for a vertex out of range, on the boundary, isolated or listed twice, and when
// sum k / 4 != chi on a closed mesh (Poincare-Hopf), naming both numbers. Returns xi_f (#F).
std::vector<double> trivial_connection_field(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                             const std::vector<std::array<int, 2>>& cones, int seed_face = 0,
                                             TrivialConnectionReport* report = nullptr);

}  // namespace rsp::stages
