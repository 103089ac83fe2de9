#include "tests/support/mesh_generators_frame.h"

#include <array>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

namespace rsp::testing {

core::Mesh make_voxel_surface(const std::vector<char>& occ, int nx, int ny, int nz, int n,
                              int smoothing_iterations) {
  const int dims[3] = {nx, ny, nz};
  auto filled = [&](int x, int y, int z) {
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return false;
    return occ[x + nx * (y + ny * z)] != 0;
  };
  std::map<std::array<int, 3>, int> vid;
  std::vector<std::array<int, 3>> lattice;
  std::vector<std::array<int, 3>> tris;
  auto vertex = [&](const std::array<int, 3>& p) {
    auto it = vid.find(p);
    if (it != vid.end()) return it->second;
    const int id = static_cast<int>(lattice.size());
    vid.emplace(p, id);
    lattice.push_back(p);
    return id;
  };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (!filled(x, y, z)) continue;
        const int v[3] = {x, y, z};
        for (int a = 0; a < 3; ++a)
          for (int s = -1; s <= 1; s += 2) {
            int w[3] = {x, y, z};
            w[a] += s;
            if (filled(w[0], w[1], w[2])) continue;
            const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b x e_c = e_a
            for (int i = 0; i < n; ++i)
              for (int j = 0; j < n; ++j) {
                auto pt = [&](int di, int dj) {
                  std::array<int, 3> p;
                  p[a] = n * (v[a] + (s > 0 ? 1 : 0));
                  p[b] = n * v[b] + i + di;
                  p[c] = n * v[c] + j + dj;
                  return vertex(p);
                };
                const int p00 = pt(0, 0), p10 = pt(1, 0), p11 = pt(1, 1), p01 = pt(0, 1);
                if (s > 0) {
                  tris.push_back({p00, p10, p11});
                  tris.push_back({p00, p11, p01});
                } else {
                  tris.push_back({p00, p11, p10});
                  tris.push_back({p00, p01, p11});
                }
              }
          }
      }
  (void)dims;
  core::Mesh m;
  m.vertices.resize(static_cast<int>(lattice.size()), 3);
  for (int i = 0; i < static_cast<int>(lattice.size()); ++i)
    for (int k = 0; k < 3; ++k) m.vertices(i, k) = static_cast<double>(lattice[i][k]) / n;
  m.triangles.resize(static_cast<int>(tris.size()), 3);
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int k = 0; k < 3; ++k) m.triangles(f, k) = tris[f][k];
  for (int it = 0; it < smoothing_iterations; ++it) {
    core::MatX3d sum = core::MatX3d::Zero(m.vertices.rows(), 3);
    Eigen::VectorXd cnt = Eigen::VectorXd::Zero(m.vertices.rows());
    for (int f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int i = m.triangles(f, k), j = m.triangles(f, (k + 1) % 3);
        sum.row(i) += m.vertices.row(j);
        sum.row(j) += m.vertices.row(i);
        cnt[i] += 1;
        cnt[j] += 1;
      }
    for (int i = 0; i < m.vertices.rows(); ++i)
      m.vertices.row(i) = 0.5 * m.vertices.row(i) + 0.5 * sum.row(i) / cnt[i];
  }
  return m;
}

core::Mesh make_voxel_double_torus(int n, int smoothing_iterations) {
  const int nx = 5, ny = 3, nz = 1;
  std::vector<char> occ(nx * ny * nz, 1);
  occ[1 + nx * 1] = 0;
  occ[3 + nx * 1] = 0;
  return make_voxel_surface(occ, nx, ny, nz, n, smoothing_iterations);
}

core::Mesh read_off_triangles(const char* path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(std::string("cannot open ") + path);
  std::string head;
  in >> head;
  if (head != "OFF") throw std::runtime_error(std::string("not an OFF file: ") + path);
  int nv = 0, nf = 0, ne = 0;
  in >> nv >> nf >> ne;
  core::Mesh m;
  m.vertices.resize(nv, 3);
  for (int i = 0; i < nv; ++i) in >> m.vertices(i, 0) >> m.vertices(i, 1) >> m.vertices(i, 2);
  m.triangles.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    int k = 0;
    in >> k;
    if (k != 3) throw std::runtime_error(std::string("non-triangle face in ") + path);
    in >> m.triangles(f, 0) >> m.triangles(f, 1) >> m.triangles(f, 2);
  }
  if (!in) throw std::runtime_error(std::string("truncated OFF file: ") + path);
  return m;
}

}  // namespace rsp::testing
