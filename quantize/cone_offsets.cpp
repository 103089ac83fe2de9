#include "quantize/cone_offsets.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace rsp::quantize {

using core::HalfedgeMesh;

std::vector<std::pair<int, int>> close_cone_pairs(const HalfedgeMesh& topo, const std::vector<char>& edge_cut,
                                                  const std::vector<int>& dv, const std::vector<int>& quarters,
                                                  const Eigen::VectorXd& x, double max_distance, bool forest) {
  std::set<std::pair<int, int>> pairs;
  if (!(max_distance > 0.0)) return {};
  const int nh = topo.num_halfedges(), nf = topo.num_faces();
  auto dist = [&](int d0, int d1) {
    return std::max(std::abs(x[2 * d0] - x[2 * d1]), std::abs(x[2 * d0 + 1] - x[2 * d1 + 1]));
  };
  std::vector<int> stamp(nf, -1), front;
  std::set<int> done;  // source disk vertices
  for (int h = 0; h < nh; ++h) {
    const int v = topo.from(h);
    if (quarters[v] == 0 || !done.insert(dv[h]).second) continue;
    const int s = dv[h];
    // flood the faces of s's chart near s (every reached face has a corner within max_distance)
    front = {HalfedgeMesh::face(h)};
    stamp[front[0]] = h;
    for (size_t i = 0; i < front.size(); ++i) {
      const int f = front[i];
      for (int c = 0; c < 3; ++c) {
        const int hc = 3 * f + c, w = topo.from(hc);
        if (w != v && quarters[w] != 0 && dv[hc] != s && dist(s, dv[hc]) < max_distance)
          pairs.insert({std::min(s, dv[hc]), std::max(s, dv[hc])});
        const int tw = topo.twin(hc);
        if (tw < 0 || edge_cut[topo.edge(tw)]) continue;
        const int g = HalfedgeMesh::face(tw);
        if (stamp[g] == h) continue;
        bool near = false;
        for (int c2 = 0; c2 < 3 && !near; ++c2) near = dist(s, dv[3 * g + c2]) < max_distance;
        if (!near) continue;
        stamp[g] = h;
        front.push_back(g);
      }
    }
  }
  if (!forest) return {pairs.begin(), pairs.end()};
  std::vector<int> vertex_of(x.size() / 2, -1);
  for (int h = 0; h < nh; ++h) vertex_of[dv[h]] = topo.from(h);
  std::vector<std::pair<double, std::pair<int, int>>> by_distance;
  for (const auto& pr : pairs) by_distance.push_back({dist(pr.first, pr.second), pr});
  std::sort(by_distance.begin(), by_distance.end());
  std::vector<int> parent(topo.num_vertices());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<std::pair<int, int>> out;
  for (const auto& [d, pr] : by_distance) {
    const int ra = root(vertex_of[pr.first]), rb = root(vertex_of[pr.second]);
    if (ra == rb) continue;
    parent[ra] = rb;
    out.push_back(pr);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace rsp::quantize
