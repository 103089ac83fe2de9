#include "tests/support/rsp_test_meshes.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>

namespace rsp::test {
namespace {

core::Mesh to_mesh(const std::vector<core::Vec3>& x, const std::vector<std::array<int, 3>>& t) {
  core::Mesh m;
  m.vertices.resize(static_cast<int>(x.size()), 3);
  for (size_t i = 0; i < x.size(); ++i) m.vertices.row(i) = x[i].transpose();
  m.triangles.resize(static_cast<int>(t.size()), 3);
  for (size_t f = 0; f < t.size(); ++f)
    for (int c = 0; c < 3; ++c) m.triangles(f, c) = t[f][c];
  return m;
}

// Deterministic value in [-1, 1] from two integers (splitmix64).
double hash_unit(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return 2.0 * (static_cast<double>(z >> 11) / 9007199254740992.0) - 1.0;
}

void grid_triangles(const std::vector<std::vector<int>>& ids, int n, std::vector<std::array<int, 3>>& t) {
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const int p00 = ids[a][b], p10 = ids[a + 1][b], p01 = ids[a][b + 1], p11 = ids[a + 1][b + 1];
      if ((a + b) % 2 == 0) {
        t.push_back({p00, p10, p11});
        t.push_back({p00, p11, p01});
      } else {
        t.push_back({p00, p10, p01});
        t.push_back({p10, p11, p01});
      }
    }
}

}  // namespace

ChartMesh shifted_lattice(int n, int m, double s0, double s1, double t0, double t1, double jitter) {
  const double ds = (s1 - s0) / n, dt = (t1 - t0) / m;
  std::vector<std::array<double, 2>> pts;
  auto idx = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) pts.push_back({s0 + (i + 0.5 * (j % 2)) * ds, t0 + j * dt});
  std::vector<std::array<int, 3>> tri;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      if (j % 2 == 0) {
        tri.push_back({idx(i, j), idx(i + 1, j), idx(i, j + 1)});
        tri.push_back({idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)});
      } else {
        tri.push_back({idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
        tri.push_back({idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)});
      }
    }
  if (jitter > 0)
    for (int j = 1; j < m; ++j)
      for (int i = 1; i < n; ++i) {
        pts[idx(i, j)][0] += jitter * ds * hash_unit(2 * idx(i, j), 17);
        pts[idx(i, j)][1] += jitter * dt * hash_unit(2 * idx(i, j) + 1, 17);
      }
  // drop unreferenced points (the last point of even rows is used; keep the generic remap)
  std::vector<int> remap(pts.size(), -1);
  for (const auto& t : tri)
    for (int v : t) remap[v] = 0;
  ChartMesh out;
  std::vector<core::Vec3> x;
  int next = 0;
  for (size_t v = 0; v < pts.size(); ++v)
    if (remap[v] == 0) {
      remap[v] = next++;
      out.chart_uv.push_back(pts[v]);
      x.emplace_back(pts[v][0], pts[v][1], 0.0);
    }
  for (auto& t : tri)
    for (int& v : t) v = remap[v];
  out.mesh = to_mesh(x, tri);
  out.face_chart.assign(tri.size(), 0);
  return out;
}

ChartMesh planar_mesh(int n, double jitter) {
  return shifted_lattice(n, static_cast<int>(std::lround(n * 2 / std::sqrt(3.0))), 1.0, 2.0, 0.2, 1.2, jitter);
}

ChartMesh sphere_band_mesh(int n, double jitter) {
  const int m = static_cast<int>(std::lround(n * 1.0 / std::sqrt(3.0) * 2 * 0.9));
  ChartMesh out = shifted_lattice(n, m, 0.0, M_PI / 2, -M_PI / 4, M_PI / 4, jitter);
  for (int v = 0; v < out.mesh.num_vertices(); ++v) {
    const double lam = out.chart_uv[v][0], ph = out.chart_uv[v][1];
    out.mesh.vertices.row(v) << std::cos(ph) * std::cos(lam), std::cos(ph) * std::sin(lam), std::sin(ph);
  }
  return out;
}

ChartMesh cube_corner_mesh(int n, double warp) {
  VertexPool pool;
  std::vector<std::array<int, 3>> tri;
  ChartMesh out;
  auto emb = [](int f, double s, double t) {
    if (f == 0) return core::Vec3(1.0, s, t);
    if (f == 1) return core::Vec3(t, 1.0, s);
    return core::Vec3(s, t, 1.0);
  };
  for (int f = 0; f < 3; ++f) {
    std::vector<std::vector<int>> ids(n + 1, std::vector<int>(n + 1));
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b) {
        const double s0 = double(a) / n, t0 = double(b) / n;
        const double s = s0 + warp * std::sin(M_PI * s0) * std::sin(2 * M_PI * t0);
        const double t = t0 + warp * std::sin(2 * M_PI * s0) * std::sin(M_PI * t0);
        ids[a][b] = pool.id(emb(f, s, t));
      }
    const size_t before = tri.size();
    grid_triangles(ids, n, tri);
    out.face_chart.insert(out.face_chart.end(), tri.size() - before, f);
  }
  out.mesh = to_mesh(pool.x, tri);
  return out;
}

std::array<double, 2> cube_chart(int chart, const core::Vec3& p) {
  if (chart == 0) return {p.y(), p.z()};
  if (chart == 1) return {p.z(), p.x()};
  return {p.x(), p.y()};
}

std::array<core::Vec3, 2> cube_chart_axes(int chart) {
  const core::Vec3 e[3] = {core::Vec3::UnitX(), core::Vec3::UnitY(), core::Vec3::UnitZ()};
  if (chart == 0) return {e[1], e[2]};
  if (chart == 1) return {e[2], e[0]};
  return {e[0], e[1]};
}

std::array<core::Vec3, 2> spherified_cube_axes(int cube_face) {
  const int ax = cube_face / 2;
  const double sg = cube_face % 2 == 0 ? 1.0 : -1.0;
  core::Vec3 nrm = core::Vec3::Zero(), a1 = core::Vec3::Zero();
  nrm[ax] = sg;
  a1[(ax + 1) % 3] = 1.0;
  return {a1, nrm.cross(a1)};
}

ChartMesh spherified_cube_mesh(int n) {
  VertexPool pool;
  std::vector<std::array<int, 3>> tri;
  ChartMesh out;
  for (int f = 0; f < 6; ++f) {
    const int ax = f / 2;
    const double sg = f % 2 == 0 ? 1.0 : -1.0;
    core::Vec3 nrm = core::Vec3::Zero();
    nrm[ax] = sg;
    const auto axes = spherified_cube_axes(f);
    std::vector<std::vector<int>> ids(n + 1, std::vector<int>(n + 1));
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b) {
        const double ga = -1.0 + 2.0 * a / n, gb = -1.0 + 2.0 * b / n;
        const core::Vec3 p = nrm + ga * axes[0] + gb * axes[1];
        ids[a][b] = pool.id(p / p.norm());
      }
    const size_t before = tri.size();
    grid_triangles(ids, n, tri);
    out.face_chart.insert(out.face_chart.end(), tri.size() - before, f);
  }
  out.mesh = to_mesh(pool.x, tri);
  return out;
}

ChartMesh planar_annulus(int n_around, int n_radial, double r0, double r1) {
  std::vector<core::Vec3> x;
  std::vector<std::array<int, 3>> tri;
  ChartMesh out;
  for (int j = 0; j <= n_radial; ++j)
    for (int i = 0; i < n_around; ++i) {
      const double r = r0 + (r1 - r0) * j / n_radial;
      const double a = 2 * M_PI * (i + 0.5 * (j % 2)) / n_around;
      x.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
      out.chart_uv.push_back({a, r});
    }
  auto id = [&](int i, int j) { return j * n_around + (i % n_around); };
  for (int j = 0; j < n_radial; ++j)
    for (int i = 0; i < n_around; ++i) {
      // (angle, radius) is a clockwise chart of the plane: list the lattice triangles reversed.
      if (j % 2 == 0) {
        tri.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
        tri.push_back({id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)});
      } else {
        tri.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
        tri.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      }
    }
  out.mesh = to_mesh(x, tri);
  out.face_chart.assign(tri.size(), 0);
  return out;
}

std::vector<core::Vec3> circumcenters(const core::Mesh& m) {
  std::vector<core::Vec3> cc(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const core::Vec3 A = m.vertices.row(m.triangles(f, 0)).transpose();
    const core::Vec3 B = m.vertices.row(m.triangles(f, 1)).transpose();
    const core::Vec3 C = m.vertices.row(m.triangles(f, 2)).transpose();
    const double a2 = (B - C).squaredNorm(), b2 = (C - A).squaredNorm(), c2 = (A - B).squaredNorm();
    const double wa = a2 * (b2 + c2 - a2), wb = b2 * (c2 + a2 - b2), wc = c2 * (a2 + b2 - c2);
    cc[f] = (wa * A + wb * B + wc * C) / (wa + wb + wc);
  }
  return cc;
}

}  // namespace rsp::test
