#include "stages/frame_field/connection_laplacian.h"

namespace rsp::stages {
namespace {

using Triplet = Eigen::Triplet<double>;

// Adds the 2x2 real block of complex entry c at (i, j).
void add_block(std::vector<Triplet>& t, int i, int j, Complex c) {
  t.emplace_back(2 * i, 2 * j, c.real());
  t.emplace_back(2 * i, 2 * j + 1, -c.imag());
  t.emplace_back(2 * i + 1, 2 * j, c.imag());
  t.emplace_back(2 * i + 1, 2 * j + 1, c.real());
}

}  // namespace

double connection_edge_weight(const core::HalfedgeMesh& topo, const core::Geometry& geom, int e) {
  const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
  const double l = geom.halfedge_length[h0];
  return 3.0 * l * l / (2.0 * (geom.face_area[h0 / 3] + geom.face_area[h1 / 3]));
}

// Hermitian form z* A z restricted to unknowns: A_ii += w, A_jj += w, A_ji -= w r, A_ij -= w conj(r)
// for E = w |z_j - r z_i|^2 with i = f0, j = f1.
ConnectionSystem assemble_connection_laplacian(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                               const std::vector<int>& unknown, int n,
                                               const std::vector<Complex>& known,
                                               const std::vector<double>& edge_scale) {
  ConnectionSystem s;
  std::vector<Triplet> t;
  t.reserve(static_cast<size_t>(topo.num_edges()) * 16);
  s.rhs = Eigen::VectorXd::Zero(2 * n);
  s.mass.resize(2 * n);
  for (int f = 0; f < topo.num_faces(); ++f)
    if (unknown[f] >= 0) s.mass[2 * unknown[f]] = s.mass[2 * unknown[f] + 1] = geom.face_area[f];
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    if (h1 < 0) continue;
    const int f0 = h0 / 3, f1 = h1 / 3;
    double w = connection_edge_weight(topo, geom, e);
    if (!edge_scale.empty()) w *= edge_scale[e];
    const Complex r = std::polar(1.0, 4.0 * geom.edge_transport[e]);
    const int i = unknown[f0], j = unknown[f1];
    if (i >= 0) add_block(t, i, i, w);
    if (j >= 0) add_block(t, j, j, w);
    if (i >= 0 && j >= 0) {
      add_block(t, j, i, -w * r);
      add_block(t, i, j, -w * std::conj(r));
    } else if (j >= 0) {  // f0 known: row j gets -A_ji z_i = w r z_i
      block_put(s.rhs, j, block_get(s.rhs, j) + w * r * known[f0]);
    } else if (i >= 0) {  // f1 known: row i gets w conj(r) z_j
      block_put(s.rhs, i, block_get(s.rhs, i) + w * std::conj(r) * known[f1]);
    }
  }
  s.a.resize(2 * n, 2 * n);
  s.a.setFromTriplets(t.begin(), t.end());
  s.a.makeCompressed();
  return s;
}

}  // namespace rsp::stages
