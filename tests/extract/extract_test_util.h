// Helpers shared by the extract tests: canonical comparison of quad meshes and valence counts.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "extract/quad_mesh.h"

namespace rsp::testing {

// Quads as position-keyed canonical cycles (rotation with the smallest key first), sorted: equal
// for two meshes iff they are isomorphic with matching vertex positions (up to `grid` rounding).
inline std::vector<std::array<long long, 12>> canonical_quads(const extract::QuadMesh& m, double grid = 1e-7) {
  auto key = [&](int v) {
    return std::array<long long, 3>{std::llround(m.vertices(v, 0) / grid), std::llround(m.vertices(v, 1) / grid),
                                    std::llround(m.vertices(v, 2) / grid)};
  };
  std::vector<std::array<long long, 12>> out;
  for (const auto& q : m.quads) {
    std::array<std::array<long long, 3>, 4> k = {key(q[0]), key(q[1]), key(q[2]), key(q[3])};
    const int s = static_cast<int>(std::min_element(k.begin(), k.end()) - k.begin());
    std::array<long long, 12> c;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j) c[3 * i + j] = k[(s + i) % 4][j];
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// valence -> number of vertices, separately for interior and boundary vertices.
inline std::map<int, int> valence_histogram(const extract::QuadMeshCheck& c, bool boundary) {
  std::map<int, int> h;
  for (size_t v = 0; v < c.valence.size(); ++v)
    if ((c.on_boundary[v] != 0) == boundary) ++h[c.valence[v]];
  return h;
}

}  // namespace rsp::testing
