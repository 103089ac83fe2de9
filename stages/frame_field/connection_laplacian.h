// Connection Laplacian on faces acting on 4th powers z_f = exp(4 i xi_f) of a cross field
// (Knoppel et al. 2013), shared by the smooth and curvature modes (cross_field.h):
//   E(z) = sum over interior edges e of w_e |z_f1 - exp(4 i T_e) z_f0|^2,
// T_e = Geometry::edge_transport (f0 -> f1), w_e = 3 l_e^2 / (2 (A_f0 + A_f1)) (edge length over
// the centroid distance, always positive). Complex numbers are 2x2 real blocks [re -im; im re].
#pragma once
#include <complex>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/sparse_solver.h"

namespace rsp::stages {

using Complex = std::complex<double>;

// w_e above (interior edge e).
double connection_edge_weight(const core::HalfedgeMesh& topology, const core::Geometry& geometry, int e);

struct ConnectionSystem {
  core::SparseMatrix a;   // 2n x 2n Hermitian form restricted to the n unknown faces (SPSD)
  Eigen::VectorXd rhs;    // 2n: -A_uk z_k (known faces moved to the right-hand side)
  Eigen::VectorXd mass;   // 2n: face areas, duplicated
};

// unknown: #F, unknown id in [0, n) or -1 for a known face; known: #F, z of the known faces.
// edge_scale: #E or empty; multiplies w_e (curvature-dependent diffusion).
ConnectionSystem assemble_connection_laplacian(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                               const std::vector<int>& unknown, int n,
                                               const std::vector<Complex>& known,
                                               const std::vector<double>& edge_scale = {});

inline Complex block_get(const Eigen::VectorXd& x, int i) { return {x[2 * i], x[2 * i + 1]}; }
inline void block_put(Eigen::VectorXd& x, int i, Complex c) {
  x[2 * i] = c.real();
  x[2 * i + 1] = c.imag();
}

}  // namespace rsp::stages
