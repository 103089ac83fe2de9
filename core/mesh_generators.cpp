#include "core/mesh_generators.h"

#include <cmath>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "core/error.h"

namespace rsp::core {
namespace {

Mesh from_lists(const std::vector<Vec3>& v, const std::vector<Eigen::Vector3i>& f) {
  Mesh m;
  m.vertices.resize(static_cast<int>(v.size()), 3);
  m.triangles.resize(static_cast<int>(f.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.vertices.row(i) = v[i].transpose();
  for (size_t i = 0; i < f.size(); ++i) m.triangles.row(i) = f[i].transpose();
  return m;
}

// Deterministic hash-based pseudo-random value in [-1, 1].
double jitter_value(int i, int j, int salt) {
  unsigned h = static_cast<unsigned>(i) * 73856093u ^ static_cast<unsigned>(j) * 19349663u ^
               static_cast<unsigned>(salt) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return (h % 20001u) / 10000.0 - 1.0;
}

}  // namespace

Mesh make_icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                    {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f.swap(g);
  }
  return from_lists(v, f);
}

Mesh make_torus(int n_major, int n_minor, double major_radius, double minor_radius) {
  RSP_ASSERT(n_major >= 3 && n_minor >= 3, "torus needs at least 3 x 3 cells");
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < n_major; ++i)
    for (int j = 0; j < n_minor; ++j) {
      const double a = 2 * M_PI * i / n_major, b = 2 * M_PI * j / n_minor;
      v.push_back({(major_radius + minor_radius * std::cos(b)) * std::cos(a),
                   (major_radius + minor_radius * std::cos(b)) * std::sin(a), minor_radius * std::sin(b)});
    }
  auto id = [&](int i, int j) { return ((i + n_major) % n_major) * n_minor + (j + n_minor) % n_minor; };
  for (int i = 0; i < n_major; ++i)
    for (int j = 0; j < n_minor; ++j) {
      // (a along the major circle, b around the tube) is ccw about the outward normal.
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return from_lists(v, f);
}

Mesh make_open_cylinder(int n_around, int n_height, double height) {
  RSP_ASSERT(n_around >= 3 && n_height >= 1, "cylinder needs n_around >= 3, n_height >= 1");
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j <= n_height; ++j)
    for (int i = 0; i < n_around; ++i) {
      const double a = 2 * M_PI * i / n_around;
      v.push_back({std::cos(a), std::sin(a), height * j / n_height});
    }
  auto id = [&](int i, int j) { return j * n_around + (i % n_around); };
  for (int j = 0; j < n_height; ++j)
    for (int i = 0; i < n_around; ++i) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return from_lists(v, f);
}

Mesh make_disk(int n_rings) {
  RSP_ASSERT(n_rings >= 1, "disk needs at least one ring");
  std::vector<Vec3> v = {{0, 0, 0}};
  std::vector<int> ring_start = {0};
  for (int k = 1; k <= n_rings; ++k) {
    ring_start.push_back(static_cast<int>(v.size()));
    for (int i = 0; i < 6 * k; ++i) {
      const double a = 2 * M_PI * i / (6 * k), r = static_cast<double>(k) / n_rings;
      v.push_back({r * std::cos(a), r * std::sin(a), 0});
    }
  }
  std::vector<Eigen::Vector3i> f;
  // Ring k (6k vertices) against ring k-1 (6(k-1) vertices): sector s has k outer and k-1 inner
  // steps; walk both rings together.
  for (int k = 1; k <= n_rings; ++k) {
    const int no = 6 * k, ni = 6 * (k - 1);
    auto outer = [&](int i) { return ring_start[k] + (i % no); };
    auto inner = [&](int i) { return k == 1 ? 0 : ring_start[k - 1] + (i % ni); };
    int io = 0, ii = 0;
    for (int s = 0; s < 6; ++s) {
      for (int step = 0; step < k; ++step) {
        f.push_back({inner(ii), outer(io), outer(io + 1)});
        ++io;
        if (step < k - 1) {
          f.push_back({inner(ii), outer(io), inner(ii + 1)});
          ++ii;
        }
      }
    }
  }
  return from_lists(v, f);
}

Mesh make_grid(int n_x, int n_y, double width, double height, double jitter) {
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> f;
  const double hx = width / n_x, hy = height / n_y;
  for (int j = 0; j <= n_y; ++j)
    for (int i = 0; i <= n_x; ++i) {
      double x = i * hx, y = j * hy;
      if (jitter > 0 && i > 0 && j > 0 && i < n_x && j < n_y) {
        x += jitter * hx * jitter_value(i, j, 1);
        y += jitter * hy * jitter_value(i, j, 2);
      }
      v.push_back({x, y, 0});
    }
  auto id = [&](int i, int j) { return j * (n_x + 1) + i; };
  for (int j = 0; j < n_y; ++j)
    for (int i = 0; i < n_x; ++i) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return from_lists(v, f);
}

Mesh make_cube(int n) {
  RSP_ASSERT(n >= 1, "cube needs n >= 1");
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> f;
  std::map<std::tuple<int, int, int>, int> index;  // integer lattice point -> vertex id
  auto vid = [&](const Eigen::Vector3i& p) {
    auto key = std::make_tuple(p[0], p[1], p[2]);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    v.push_back(Vec3(p[0], p[1], p[2]) * (2.0 / n) - Vec3::Ones());
    return index[key] = static_cast<int>(v.size()) - 1;
  };
  // Each face: origin o and in-plane axes a, b with a x b = outward normal.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3i o = Eigen::Vector3i::Zero(), a = Eigen::Vector3i::Zero(), b = Eigen::Vector3i::Zero();
      const int ia = (axis + 1) % 3, ib = (axis + 2) % 3;
      o[axis] = side * n;
      a[ia] = 1;
      b[ib] = 1;
      if (side == 0) std::swap(a, b);  // outward normal is -axis
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          Eigen::Vector3i p00 = o + i * a + j * b, p10 = p00 + a, p11 = p00 + a + b, p01 = p00 + b;
          // fix the origin for the swapped (side 0) case: lattice points must stay in [0, n]^3
          f.push_back({vid(p00), vid(p10), vid(p11)});
          f.push_back({vid(p00), vid(p11), vid(p01)});
        }
    }
  return from_lists(v, f);
}

Mesh make_spherified_cube(int n) {
  Mesh m = make_cube(n);
  for (int i = 0; i < m.num_vertices(); ++i) m.vertices.row(i).normalize();
  return m;
}

}  // namespace rsp::core
