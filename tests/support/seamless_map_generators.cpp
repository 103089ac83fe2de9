#include "tests/support/seamless_map_generators.h"

#include <cmath>
#include <random>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "quantize/grid_math.h"

namespace rsp::testing {

using core::HalfedgeMesh;
using Eigen::Vector2d;

std::vector<int> infer_edge_rotations(const core::Mesh& mesh, const std::vector<Vector2d>& uv) {
  const HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  std::vector<int> rot(topo.num_edges(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.is_boundary_edge(e)) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const Vector2d d0 = uv[HalfedgeMesh::next(h0)] - uv[h0];
    const Vector2d d1 = uv[h1] - uv[HalfedgeMesh::next(h1)];
    rot[e] = quantize::best_rotation(d0, d1);
  }
  return rot;
}

namespace {

std::vector<int> corner_quarters_of_rectangle(const core::Mesh& m, double w, double h) {
  std::vector<int> q(m.num_vertices(), 0);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double x = m.vertices(v, 0), y = m.vertices(v, 1);
    const double tx = 1e-12 * w, ty = 1e-12 * h;
    const bool cx = std::abs(x) <= tx || std::abs(x - w) <= tx, cy = std::abs(y) <= ty || std::abs(y - h) <= ty;
    if (cx && cy) q[v] = 1;
  }
  return q;
}

}  // namespace

quantize::SeamlessMap make_grid_seamless_map(int n_x, int n_y, double width, double height, double uv_scale,
                                             std::uint32_t chart_seed, double jitter, int feature_row) {
  quantize::SeamlessMap map;
  map.mesh = core::make_grid(n_x, n_y, width, height, jitter);
  const int nf = map.mesh.num_faces();
  map.corner_uv.resize(3 * nf);
  std::mt19937 rng(chart_seed);
  std::uniform_int_distribution<int> quarter(0, 3);
  std::uniform_real_distribution<double> shift(-5.0, 5.0);
  for (int f = 0; f < nf; ++f) {
    int k = 0;
    Vector2d t = Vector2d::Zero();
    if (chart_seed != 0) {
      k = quarter(rng);
      t = Vector2d(shift(rng), shift(rng));
    }
    for (int c = 0; c < 3; ++c) {
      const int v = map.mesh.triangles(f, c);
      const Vector2d p(map.mesh.vertices(v, 0), map.mesh.vertices(v, 1));
      map.corner_uv[3 * f + c] = quantize::rotate_quarters(k, uv_scale * p) + t;
    }
  }
  map.edge_rotation = infer_edge_rotations(map.mesh, map.corner_uv);
  const HalfedgeMesh topo(map.mesh.triangles, map.mesh.num_vertices());
  map.edge_feature.assign(topo.num_edges(), 0);
  if (feature_row > 0 && feature_row < n_y) {
    const double y = feature_row * height / n_y;
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int h = topo.edge_h0(e);
      if (std::abs(map.mesh.vertices(topo.from(h), 1) - y) < 1e-12 &&
          std::abs(map.mesh.vertices(topo.to(h), 1) - y) < 1e-12)
        map.edge_feature[e] = 1;
    }
  }
  map.vertex_index_quarters = corner_quarters_of_rectangle(map.mesh, width, height);
  return map;
}

quantize::SeamlessMap make_flat_torus_seamless_map(int n, int m, double a, double b, double uv_scale) {
  RSP_ASSERT(n >= 3 && m >= 3, "flat torus needs n, m >= 3");
  quantize::SeamlessMap map;
  const double big_r = 1.0, small_r = 0.4;
  map.mesh.vertices.resize(n * m, 3);
  auto vid = [&](int i, int j) { return (i % n) + n * (j % m); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const double th = 2 * M_PI * i / n, ph = 2 * M_PI * j / m;
      map.mesh.vertices.row(vid(i, j)) << (big_r + small_r * std::cos(ph)) * std::cos(th),
          (big_r + small_r * std::cos(ph)) * std::sin(th), small_r * std::sin(ph);
    }
  map.mesh.triangles.resize(2 * n * m, 3);
  map.corner_uv.resize(6 * n * m);
  int f = 0;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const int ii[2][3] = {{i, i + 1, i + 1}, {i, i + 1, i}};
      const int jj[2][3] = {{j, j, j + 1}, {j, j + 1, j + 1}};
      for (int t = 0; t < 2; ++t, ++f)
        for (int c = 0; c < 3; ++c) {
          map.mesh.triangles(f, c) = vid(ii[t][c], jj[t][c]);
          map.corner_uv[3 * f + c] = uv_scale * Vector2d(a * ii[t][c] / n, b * jj[t][c] / m);
        }
    }
  map.edge_rotation = infer_edge_rotations(map.mesh, map.corner_uv);
  const HalfedgeMesh topo(map.mesh.triangles, map.mesh.num_vertices());
  map.edge_feature.assign(topo.num_edges(), 0);
  map.vertex_index_quarters.assign(n * m, 0);
  return map;
}

quantize::SeamlessMap make_box_seamless_map(int n, const Eigen::Vector3d& half, double uv_scale,
                                            bool sharp_features) {
  quantize::SeamlessMap map;
  map.mesh = core::make_cube(n);
  const core::Mesh unit = map.mesh;
  for (int v = 0; v < map.mesh.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) map.mesh.vertices(v, k) *= half[k];
  const int nf = map.mesh.num_faces();
  map.corner_uv.resize(3 * nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = unit.vertices.row(unit.triangles(f, 0));
    const Eigen::Vector3d p1 = unit.vertices.row(unit.triangles(f, 1));
    const Eigen::Vector3d p2 = unit.vertices.row(unit.triangles(f, 2));
    const Eigen::Vector3d nrm = (p1 - p0).cross(p2 - p0);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(nrm[k]) > std::abs(nrm[axis])) axis = k;
    // tangent axes (t1, t2) with t1 x t2 = outward normal
    int i1 = (axis + 1) % 3, i2 = (axis + 2) % 3;
    if (nrm[axis] < 0) std::swap(i1, i2);
    for (int c = 0; c < 3; ++c) {
      const int v = map.mesh.triangles(f, c);
      map.corner_uv[3 * f + c] = uv_scale * Vector2d(map.mesh.vertices(v, i1), map.mesh.vertices(v, i2));
    }
  }
  map.edge_rotation = infer_edge_rotations(map.mesh, map.corner_uv);
  const HalfedgeMesh topo(map.mesh.triangles, map.mesh.num_vertices());
  map.edge_feature.assign(topo.num_edges(), 0);
  map.vertex_index_quarters.assign(map.mesh.num_vertices(), 0);
  auto extremal_count = [&](int v) {
    int c = 0;
    for (int k = 0; k < 3; ++k) c += std::abs(std::abs(unit.vertices(v, k)) - 1.0) < 1e-12;
    return c;
  };
  for (int v = 0; v < map.mesh.num_vertices(); ++v)
    if (extremal_count(v) == 3) map.vertex_index_quarters[v] = 1;
  if (sharp_features)
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int h = topo.edge_h0(e);
      const int a = topo.from(h), b = topo.to(h);
      // both endpoints on the same box edge line: two shared extremal coordinates
      int shared = 0;
      for (int k = 0; k < 3; ++k)
        shared += std::abs(std::abs(unit.vertices(a, k)) - 1.0) < 1e-12 &&
                  unit.vertices(a, k) == unit.vertices(b, k);
      if (shared >= 2) map.edge_feature[e] = 1;
    }
  return map;
}

quantize::SeamlessMap make_thin_strip_seamless_map() {
  quantize::SeamlessMap m = make_grid_seamless_map(10, 10, 10.0, 10.0, 0.3, 0, 0.0, 2);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    if (std::abs(m.mesh.vertices(a, 1) - 3.0) < 1e-12 && std::abs(m.mesh.vertices(b, 1) - 3.0) < 1e-12)
      m.edge_feature[e] = 1;
  }
  return m;
}

}  // namespace rsp::testing
