#include "stages/features/feature_refine.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>

#include "core/error.h"
#include "core/halfedge.h"
#include "stages/features/feature_refine_flips.h"
#include "stages/features/feature_sectors.h"
#include <cmath>

namespace rsp::stages {
namespace {

using Pair = std::pair<int, int>;
Pair undirected(int a, int b) { return a < b ? Pair(a, b) : Pair(b, a); }
std::uint64_t key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

}  // namespace

RefineResult refine_for_constraints(const core::Mesh& mesh, const std::vector<Pair>& constrained,
                                    double wedge_split_angle_deg) {
  RefineOptions options;
  options.wedge_split_angle_deg = wedge_split_angle_deg;
  return refine_for_constraints(mesh, constrained, options);
}

RefineResult refine_for_constraints(const core::Mesh& mesh, const std::vector<Pair>& constrained,
                                    const RefineOptions& options) {
  const double wedge_split_angle_deg = options.wedge_split_angle_deg;
  RefineResult out;
  auto is_constrained = [&](int a, int b) {
    return std::binary_search(constrained.begin(), constrained.end(), undirected(a, b));
  };
  std::vector<std::array<int, 3>> tris(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f)
    tris[f] = {mesh.triangles(f, 0), mesh.triangles(f, 1), mesh.triangles(f, 2)};
  std::vector<core::Vec3> pos(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) pos[v] = mesh.vertices.row(v).transpose();

  // Pass 1: barycentre splits.
  const int nf0 = static_cast<int>(tris.size());
  for (int f = 0; f < nf0; ++f) {
    const auto t = tris[f];
    int count = 0, apex = -1;  // apex: the corner between two constrained edges
    for (int c = 0; c < 3; ++c) {
      const bool out_c = is_constrained(t[c], t[(c + 1) % 3]), in_c = is_constrained(t[(c + 2) % 3], t[c]);
      count += out_c;
      if (out_c && in_c) apex = c;
    }
    if (count < 2) continue;
    if (count == 2) {
      const core::Vec3 u = pos[t[(apex + 1) % 3]] - pos[t[apex]], w = pos[t[(apex + 2) % 3]] - pos[t[apex]];
      if (std::atan2(u.cross(w).norm(), u.dot(w)) < options.barycentre_min_apex_deg * M_PI / 180.0) continue;  // pass 2
    }
    const int m = static_cast<int>(pos.size());
    pos.push_back((pos[t[0]] + pos[t[1]] + pos[t[2]]) / 3.0);
    tris[f] = {t[0], t[1], m};
    tris.push_back({t[1], t[2], m});
    tris.push_back({t[2], t[0], m});
    ++out.barycentre_splits;
  }

  // Pass 2: midpoint splits of free edges joining two constraint vertices.
  std::vector<char> on_curve(pos.size(), 0);
  for (const Pair& p : constrained) on_curve[p.first] = on_curve[p.second] = 1;
  std::unordered_map<std::uint64_t, int> face_of;  // directed halfedge (a, b) -> face
  face_of.reserve(tris.size() * 4);
  std::vector<Pair> to_split;
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = tris[f][c], b = tris[f][(c + 1) % 3];
      face_of[key(a, b)] = f;
      if (on_curve[a] && on_curve[b] && !is_constrained(a, b)) to_split.push_back(undirected(a, b));
    }
  std::sort(to_split.begin(), to_split.end());
  to_split.erase(std::unique(to_split.begin(), to_split.end()), to_split.end());
  // Split in an order given by geometry, not vertex ids (two splits in one triangle do not commute):
  // lexicographic midpoint, then the lexicographically smaller end point (vertex-order independence).
  auto lex_less = [](const core::Vec3& a, const core::Vec3& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() != b.y() ? a.y() < b.y() : a.z() < b.z();
  };
  std::sort(to_split.begin(), to_split.end(), [&](const Pair& p, const Pair& q) {
    const core::Vec3 mp = 0.5 * (pos[p.first] + pos[p.second]), mq = 0.5 * (pos[q.first] + pos[q.second]);
    if (lex_less(mp, mq)) return true;
    if (lex_less(mq, mp)) return false;
    const core::Vec3 lp = lex_less(pos[p.first], pos[p.second]) ? pos[p.first] : pos[p.second];
    const core::Vec3 lq = lex_less(pos[q.first], pos[q.second]) ? pos[q.first] : pos[q.second];
    return lex_less(lp, lq);
  });

  // Replaces directed edge (a, b) of face f = (a, b, k) by (a, m, k) and adds (m, b, k).
  auto split_side = [&](int a, int b, int m) {
    auto it = face_of.find(key(a, b));
    if (it == face_of.end()) return;
    const int f = it->second;
    face_of.erase(it);
    int c = 0;
    while (!(tris[f][c] == a && tris[f][(c + 1) % 3] == b)) ++c;
    const int k = tris[f][(c + 2) % 3];
    const int g = static_cast<int>(tris.size());
    tris[f] = {a, m, k};
    tris.push_back({m, b, k});
    face_of[key(a, m)] = f;
    face_of[key(m, k)] = f;
    face_of[key(k, m)] = g;
    face_of[key(m, b)] = g;
    face_of[key(b, k)] = g;
  };
  for (const Pair& e : to_split) {
    const int a = e.first, b = e.second;
    RSP_ASSERT(face_of.count(key(a, b)) || face_of.count(key(b, a)), "edge to split vanished");
    const int m = static_cast<int>(pos.size());
    pos.push_back(0.5 * (pos[a] + pos[b]));
    split_side(a, b, m);
    split_side(b, a, m);
    ++out.midpoint_splits;
  }

  // Pass 3: narrow sectors between constrained edges get >= 4 triangles at their vertex.
  // 4 faces give steps of about (90 deg - alpha) / 3 < 30 deg; 8 were tried on M4 and converged worse.
  const int min_wedge_faces = 4;
  for (int round = 0; round < 2 && wedge_split_angle_deg > 0.0 && !constrained.empty(); ++round) {
    core::MatX3i t(static_cast<int>(tris.size()), 3);
    for (int f = 0; f < t.rows(); ++f)
      for (int c = 0; c < 3; ++c) t(f, c) = tris[f][c];
    const core::HalfedgeMesh topo(t, static_cast<int>(pos.size()));
    std::vector<double> corner_angle(topo.num_halfedges());
    for (int h = 0; h < topo.num_halfedges(); ++h) {
      const int f = h / 3, c = h % 3;
      const core::Vec3 a = pos[tris[f][(c + 1) % 3]] - pos[tris[f][c]], b = pos[tris[f][(c + 2) % 3]] - pos[tris[f][c]];
      corner_angle[h] = std::atan2(a.cross(b).norm(), a.dot(b));
    }
    std::vector<char> edge_constrained(topo.num_edges());
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int h = topo.edge_h0(e);
      edge_constrained[e] = is_constrained(topo.from(h), topo.to(h));
    }
    std::vector<Pair> wedge_edges;
    for (const FeatureSector& s : feature_sectors(topo, corner_angle, edge_constrained)) {
      if (s.angle >= wedge_split_angle_deg * M_PI / 180.0 || static_cast<int>(s.corners.size()) >= min_wedge_faces)
        continue;
      for (int h : s.corners) {
        const int a = topo.to(h), b = topo.opposite_vertex(h);  // edge opposite the sector's vertex
        if (!is_constrained(a, b)) wedge_edges.push_back(undirected(a, b));
      }
    }
    std::sort(wedge_edges.begin(), wedge_edges.end());
    wedge_edges.erase(std::unique(wedge_edges.begin(), wedge_edges.end()), wedge_edges.end());
    std::sort(wedge_edges.begin(), wedge_edges.end(), [&](const Pair& p, const Pair& q) {
      return lex_less(0.5 * (pos[p.first] + pos[p.second]), 0.5 * (pos[q.first] + pos[q.second]));
    });
    for (const Pair& e : wedge_edges) {
      const int m = static_cast<int>(pos.size());
      pos.push_back(0.5 * (pos[e.first] + pos[e.second]));
      split_side(e.first, e.second, m);
      split_side(e.second, e.first, m);
      ++out.wedge_splits;
    }
    if (wedge_edges.empty()) break;
  }

  // Pass 4: flips that raise the minimum angle near the new vertices.
  if (options.flip_slivers) {
    RefineFlipOptions fo;
    fo.max_dihedral_deg = options.flip_max_dihedral_deg;
    fo.below_angle_deg = options.flip_below_angle_deg;
    fo.wedge_angle_deg = wedge_split_angle_deg > 0.0 ? wedge_split_angle_deg : 0.0;
    fo.min_wedge_faces = min_wedge_faces;
    out.sliver_flips = flip_refined_slivers(tris, pos, constrained, mesh.num_vertices(), fo);
  }

  out.mesh.vertices.resize(static_cast<int>(pos.size()), 3);
  for (int v = 0; v < static_cast<int>(pos.size()); ++v) out.mesh.vertices.row(v) = pos[v].transpose();
  out.mesh.triangles.resize(static_cast<int>(tris.size()), 3);
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) out.mesh.triangles(f, c) = tris[f][c];
  return out;
}

}  // namespace rsp::stages
