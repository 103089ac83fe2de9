#include "stages/features/feature_strips.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "core/union_find.h"

namespace rsp::stages {

StripStats narrow_strip_stats(const core::Mesh& mesh, const core::HalfedgeMesh& topo,
                              const std::vector<char>& edge_constrained, double angle_deg, double max_gap) {
  StripStats out;
  const int nv = topo.num_vertices(), ne = topo.num_edges();
  auto pos = [&](int v) { return core::Vec3(mesh.vertices.row(v).transpose()); };
  std::vector<std::vector<int>> along(nv);  // constrained neighbours
  std::vector<double> along_length(nv, 0.0);  // total length of the constrained edges at a vertex
  for (int e = 0; e < ne; ++e)
    if (edge_constrained[e]) {
      const int h = topo.edge_h0(e), a = topo.from(h), b = topo.to(h);
      along[a].push_back(b);
      along[b].push_back(a);
      const double len = (pos(a) - pos(b)).norm();
      along_length[a] += len;
      along_length[b] += len;
    }
  // Smallest angle (radians, in [0, pi/2]) between the lines of a constrained edge at p and one at q.
  auto curve_angle = [&](int p, int q) {
    double best = M_PI / 2;
    for (int a : along[p]) {
      const core::Vec3 t = (pos(a) - pos(p)).normalized();
      for (int b : along[q]) {
        const core::Vec3 s = (pos(b) - pos(q)).normalized();
        best = std::min(best, std::acos(std::min(1.0, std::fabs(t.dot(s)))));
      }
    }
    return best;
  };
  // Constrained networks (connected over constrained edges) and their edge counts: a rung needs two
  // networks of at least kStripMinNetworkEdges edges (noise specks, e.g. spot's with the noise filter off,
  // are not curves a strip lies between).
  core::UnionFind networks(nv);
  for (int e = 0; e < ne; ++e)
    if (edge_constrained[e]) networks.unite(topo.from(topo.edge_h0(e)), topo.to(topo.edge_h0(e)));
  std::vector<int> network_edges(nv, 0);
  for (int e = 0; e < ne; ++e)
    if (edge_constrained[e]) ++network_edges[networks.find(topo.from(topo.edge_h0(e)))];
  auto on_long_network = [&](int v) { return network_edges[networks.find(v)] >= kStripMinNetworkEdges; };
  std::vector<int> stamp(nv, -1), depth(nv, 0);
  // Is q within kStripCurveSteps constrained edges of p? (breadth-first search along the curves)
  auto near_along_curves = [&](int p, int q, int tag) {
    std::queue<int> queue;
    queue.push(p);
    stamp[p] = tag;
    depth[p] = 0;
    while (!queue.empty()) {
      const int x = queue.front();
      queue.pop();
      if (x == q) return true;
      if (depth[x] >= kStripCurveSteps) continue;
      for (int w : along[x])
        if (stamp[w] != tag) {
          stamp[w] = tag;
          depth[w] = depth[x] + 1;
          queue.push(w);
        }
    }
    return false;
  };
  const double limit = angle_deg * M_PI / 180.0;
  std::vector<char> converging(ne, 0);
  std::vector<double> angle(ne, 0.0);
  for (int e = 0; e < ne; ++e) {
    if (edge_constrained[e] || topo.is_boundary_edge(e)) continue;
    const int h = topo.edge_h0(e), p = topo.from(h), q = topo.to(h);
    if (along[p].empty() || along[q].empty() || !on_long_network(p) || !on_long_network(q) ||
        near_along_curves(p, q, e))
      continue;
    ++out.rungs;
    angle[e] = curve_angle(p, q);
    const double mean_curve_edge = (along_length[p] + along_length[q]) / double(along[p].size() + along[q].size());
    if (angle[e] >= limit && (pos(p) - pos(q)).norm() <= max_gap * mean_curve_edge) {
      converging[e] = 1;
      ++out.converging_rungs;
    }
  }
  // Runs: converging rungs sharing a triangle.
  core::UnionFind runs(ne);
  for (int f = 0; f < topo.num_faces(); ++f) {
    int first = -1;
    for (int c = 0; c < 3; ++c) {
      const int e = topo.edge(core::HalfedgeMesh::halfedge(f, c));
      if (!converging[e]) continue;
      if (first < 0)
        first = e;
      else
        runs.unite(first, e);
    }
  }
  std::vector<int> size(ne, 0);
  std::vector<double> max_angle(ne, 0.0);
  for (int e = 0; e < ne; ++e)
    if (converging[e]) {
      const int r = runs.find(e);
      ++size[r];
      max_angle[r] = std::max(max_angle[r], angle[e]);
    }
  for (int r = 0; r < ne; ++r)
    if (size[r] > out.longest_run || (size[r] == out.longest_run && size[r] > 0 &&
                                      max_angle[r] * 180.0 / M_PI > out.longest_run_max_angle_deg)) {
      out.longest_run = size[r];
      out.longest_run_max_angle_deg = max_angle[r] * 180.0 / M_PI;
    }
  return out;
}

}  // namespace rsp::stages
