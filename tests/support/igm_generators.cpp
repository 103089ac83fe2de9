#include "tests/support/igm_generators.h"

#include <cmath>
#include <complex>
#include <random>

#include "core/halfedge.h"
#include "core/mesh_generators.h"

namespace rsp::testing {
namespace {

using core::HalfedgeMesh;
using quantize::IntegerGridMap;

void size_arrays(IntegerGridMap& igm) {
  HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  igm.corner_uv.assign(3 * igm.mesh.num_faces(), Eigen::Vector2d::Zero());
  igm.edge_transition.assign(topo.num_edges(), {});
  igm.edge_feature.assign(topo.num_edges(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) igm.edge_feature[e] = topo.is_boundary_edge(e) ? 1 : 0;
  igm.vertex_index_quarters.assign(igm.mesh.num_vertices(), 0);
}

Eigen::Vector2d rot(const Eigen::Vector2d& p, int r) {
  Eigen::Vector2d q = p;
  for (int i = 0; i < ((r % 4) + 4) % 4; ++i) q = Eigen::Vector2d(-q.y(), q.x());
  return q;
}

}  // namespace

void compute_transitions_from_uv(IntegerGridMap& igm) {
  HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  igm.edge_transition.assign(topo.num_edges(), {});
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.is_boundary_edge(e)) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const Eigen::Vector2d l0 = igm.corner_uv[h0], l1 = igm.corner_uv[HalfedgeMesh::next(h0)];
    const Eigen::Vector2d r0 = igm.corner_uv[HalfedgeMesh::next(h1)], r1 = igm.corner_uv[h1];
    const std::complex<double> ratio =
        std::complex<double>(r1.x() - r0.x(), r1.y() - r0.y()) / std::complex<double>(l1.x() - l0.x(), l1.y() - l0.y());
    const int r = ((static_cast<int>(std::lround(std::arg(ratio) / (M_PI / 2))) % 4) + 4) % 4;
    const Eigen::Vector2d t = r0 - rot(l0, r);
    igm.edge_transition[e] = {r, std::llround(t.x()), std::llround(t.y())};
  }
}

IntegerGridMap make_planar_grid_igm(int n_mesh, int scale, double jitter) {
  IntegerGridMap igm;
  igm.mesh = core::make_grid(n_mesh, n_mesh, 1.0, 1.0, jitter);
  size_arrays(igm);
  for (int f = 0; f < igm.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = igm.mesh.triangles(f, c);
      igm.corner_uv[3 * f + c] = scale * Eigen::Vector2d(igm.mesh.vertices(v, 0), igm.mesh.vertices(v, 1));
    }
  // Boundary cone index (uv angle (2 - q) pi/2): the 4 square corners have q = 1.
  for (int v : {0, n_mesh, n_mesh * (n_mesh + 1), (n_mesh + 1) * (n_mesh + 1) - 1}) igm.vertex_index_quarters[v] = 1;
  compute_transitions_from_uv(igm);
  return igm;
}

IntegerGridMap make_cube_igm(int n_mesh, int scale) {
  IntegerGridMap igm;
  igm.mesh = core::make_cube(n_mesh);
  size_arrays(igm);
  const auto& X = igm.mesh.vertices;
  std::vector<Eigen::Vector3d> normal(igm.mesh.num_faces());
  for (int f = 0; f < igm.mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = X.row(igm.mesh.triangles(f, 0)), p1 = X.row(igm.mesh.triangles(f, 1)),
                          p2 = X.row(igm.mesh.triangles(f, 2));
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0).normalized();
    normal[f] = n;
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    a[(axis + 1) % 3] = 1;
    b[(axis + 2) % 3] = 1;
    if (a.cross(b).dot(n) < 0) std::swap(a, b);  // (a, b, outward normal) right-handed
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d p = (Eigen::Vector3d(X.row(igm.mesh.triangles(f, c))) + Eigen::Vector3d::Ones()) / 2;
      igm.corner_uv[3 * f + c] = scale * Eigen::Vector2d(p.dot(a), p.dot(b));
    }
  }
  compute_transitions_from_uv(igm);
  HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  for (int e = 0; e < topo.num_edges(); ++e)
    igm.edge_feature[e] = normal[HalfedgeMesh::face(topo.edge_h0(e))].dot(normal[HalfedgeMesh::face(topo.edge_h1(e))]) < 0.5;
  for (int v = 0; v < igm.mesh.num_vertices(); ++v)
    if ((X.row(v).cwiseAbs().array() > 1 - 1e-12).all()) igm.vertex_index_quarters[v] = 1;
  return igm;
}

IntegerGridMap make_torus_igm(int n_major, int n_minor, int a, int b) {
  IntegerGridMap igm;
  igm.mesh = core::make_torus(n_major, n_minor);
  size_arrays(igm);
  for (int f = 0; f < igm.mesh.num_faces(); ++f) {
    const int v0 = igm.mesh.triangles(f, 0);
    const int i0 = v0 / n_minor, j0 = v0 % n_minor;
    for (int c = 0; c < 3; ++c) {
      const int v = igm.mesh.triangles(f, c);
      int i = v / n_minor, j = v % n_minor;
      if (i - i0 > n_major / 2) i -= n_major;
      if (i0 - i > n_major / 2) i += n_major;
      if (j - j0 > n_minor / 2) j -= n_minor;
      if (j0 - j > n_minor / 2) j += n_minor;
      igm.corner_uv[3 * f + c] = Eigen::Vector2d(static_cast<double>(a) * i / n_major, static_cast<double>(b) * j / n_minor);
    }
  }
  compute_transitions_from_uv(igm);
  return igm;
}

void randomize_charts(IntegerGridMap& igm, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> rk(0, 3), rt(-7, 7);
  for (int f = 0; f < igm.mesh.num_faces(); ++f) {
    const int k = rk(rng);
    const Eigen::Vector2d t(rt(rng), rt(rng));
    for (int c = 0; c < 3; ++c) igm.corner_uv[3 * f + c] = rot(igm.corner_uv[3 * f + c], k) + t;
  }
  compute_transitions_from_uv(igm);
}

void add_uv_noise(IntegerGridMap& igm, double amplitude, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (auto& p : igm.corner_uv) p += Eigen::Vector2d(u(rng), u(rng));
}

void move_vertex_uv(IntegerGridMap& igm, int v, double du, double dv) {
  HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  const std::vector<int> ring = topo.vertex_corners(v);
  // Rotation of each corner chart relative to the first, from the ccw chain of transitions.
  int r = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    if (i > 0) {
      const int shared = HalfedgeMesh::prev(ring[i - 1]);
      const int e = topo.edge(shared);
      const int re = igm.edge_transition[e].rotation;
      r += topo.edge_h0(e) == shared ? re : -re;
    }
    igm.corner_uv[ring[i]] += rot(Eigen::Vector2d(du, dv), r);
  }
}

}  // namespace rsp::testing
