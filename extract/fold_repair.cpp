#include "extract/fold_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <map>
#include <set>

#include "core/union_find.h"
#include "extract/exact_predicates.h"

namespace rsp::extract {
namespace {

using core::HalfedgeMesh;

struct Region {
  std::vector<int> faces;
  // Filled by check_region:
  std::vector<int> loop_vertices;             // boundary loop (mesh vertex ids), region on the left
  std::vector<Eigen::Vector2d> loop_uv;       // their uvs in the seed chart
  std::vector<int> interior_vertices;
  std::vector<std::array<int, 3>> ears;       // indices into loop_vertices
};

// Segments a-b and c-d intersect (closed, exact).
bool segments_intersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        const Eigen::Vector2d& d) {
  const int o1 = orient2d(a, b, c), o2 = orient2d(a, b, d), o3 = orient2d(c, d, a), o4 = orient2d(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  auto on = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) && std::min(p.y(), q.y()) <= r.y() &&
           r.y() <= std::max(p.y(), q.y());
  };
  return (o1 == 0 && on(a, b, c)) || (o2 == 0 && on(a, b, d)) || (o3 == 0 && on(c, d, a)) || (o4 == 0 && on(c, d, b));
}

// Ear clipping of a simple ccw polygon with exact predicates; false if it gets stuck.
bool ear_clip(const std::vector<Eigen::Vector2d>& P, std::vector<std::array<int, 3>>& ears) {
  std::vector<int> idx(P.size());
  for (size_t i = 0; i < P.size(); ++i) idx[i] = static_cast<int>(i);
  while (idx.size() > 3) {
    bool clipped = false;
    const int n = static_cast<int>(idx.size());
    for (int i = 0; i < n && !clipped; ++i) {
      const int a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
      if (orient2d(P[a], P[b], P[c]) <= 0) continue;
      bool empty = true;
      for (int j : idx) {
        if (j == a || j == b || j == c) continue;
        if (orient2d(P[a], P[b], P[j]) >= 0 && orient2d(P[b], P[c], P[j]) >= 0 && orient2d(P[c], P[a], P[j]) >= 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      ears.push_back({a, b, c});
      idx.erase(idx.begin() + i);
      clipped = true;
    }
    if (!clipped) return false;
  }
  if (orient2d(P[idx[0]], P[idx[1]], P[idx[2]]) <= 0) return false;
  ears.push_back({idx[0], idx[1], idx[2]});
  return true;
}

// blocked: per edge, edges that must stay (feature edges; in sector mode also the cuts at cones);
// a region may not contain one in its interior.
std::string check_region(const quantize::IntegerGridMap& igm, const HalfedgeMesh& topo, const SanitizedMap& map,
                         const std::vector<char>& blocked, Region& R) {
  std::set<int> in(R.faces.begin(), R.faces.end());
  // One chart: M[f] maps the seed chart to chart f (composed across interior edges).
  std::map<int, GridTransition> M;
  std::vector<int> stack = {R.faces[0]};
  M[R.faces[0]] = GridTransition{};
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    for (int c = 0; c < 3; ++c) {
      const int h = 3 * f + c, t = topo.twin(h);
      if (t < 0 || !in.count(HalfedgeMesh::face(t)) || M.count(HalfedgeMesh::face(t))) continue;
      M[HalfedgeMesh::face(t)] = compose(transition_across(igm, topo, h), M[f]);
      stack.push_back(HalfedgeMesh::face(t));
    }
  }
  if (M.size() != in.size()) return "region is not edge-connected";
  std::map<int, Eigen::Vector2d> vuv;  // vertex -> uv in the seed chart
  for (int f : R.faces) {
    const GridTransition inv = inverse(M[f]);
    for (int c = 0; c < 3; ++c) {
      const int v = topo.from(3 * f + c);
      const Eigen::Vector2d p = apply(inv, map.corner_uv[3 * f + c]);
      auto it = vuv.find(v);
      if (it == vuv.end()) vuv[v] = p;
      else if (!((it->second - p).norm() <= 1e-9)) return "region is not in one chart (vertex " + std::to_string(v) + ")";
    }
  }
  // Interior vertices: every incident face in the region, not on the mesh boundary.
  int num_edges = 0;
  std::set<int> edges;
  for (int f : R.faces)
    for (int c = 0; c < 3; ++c) edges.insert(topo.edge(3 * f + c));
  num_edges = static_cast<int>(edges.size());
  for (const auto& [v, p] : vuv) {
    bool all = !topo.is_boundary_vertex(v);
    for (int h : topo.vertex_corners(v)) all = all && in.count(HalfedgeMesh::face(h));
    if (!all) continue;
    if (igm.vertex_index_quarters[v] != 0) return "cone at vertex " + std::to_string(v) + " inside the region";
    R.interior_vertices.push_back(v);
  }
  for (int e : edges) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const bool interior = h1 >= 0 && in.count(HalfedgeMesh::face(h0)) && in.count(HalfedgeMesh::face(h1));
    if (interior && blocked[e])
      return (!igm.edge_feature.empty() && igm.edge_feature[e] ? "feature edge " : "cut edge ") + std::to_string(e) +
             " inside";
  }
  if (static_cast<int>(vuv.size()) - num_edges + static_cast<int>(R.faces.size()) != 1) return "region is not a disk";
  // Boundary loop.
  std::map<int, int> out;  // from vertex -> boundary halfedge
  int num_boundary = 0;
  for (int f : R.faces)
    for (int c = 0; c < 3; ++c) {
      const int h = 3 * f + c, t = topo.twin(h);
      if (t >= 0 && in.count(HalfedgeMesh::face(t))) continue;
      ++num_boundary;
      if (out.count(topo.from(h))) return "region boundary is pinched at vertex " + std::to_string(topo.from(h));
      out[topo.from(h)] = h;
    }
  int h = out.begin()->second;
  for (int i = 0; i < num_boundary; ++i) {
    R.loop_vertices.push_back(topo.from(h));
    R.loop_uv.push_back(vuv[topo.from(h)]);
    auto it = out.find(topo.to(h));
    if (it == out.end()) return "region boundary is open";
    h = it->second;
  }
  if (h != out.begin()->second) return "region has several boundary loops";
  // Simple ccw polygon (exact).
  const int n = static_cast<int>(R.loop_uv.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (segments_intersect(R.loop_uv[i], R.loop_uv[(i + 1) % n], R.loop_uv[j], R.loop_uv[(j + 1) % n]))
        return "region boundary polygon is not simple";
    }
  double area = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto &a = R.loop_uv[i], &b = R.loop_uv[(i + 1) % n];
    area += a.x() * b.y() - a.y() * b.x();
  }
  if (!(area > 0)) return "region boundary polygon is not ccw";
  if (!ear_clip(R.loop_uv, R.ears)) return "ear clipping failed";
  return "";
}

}  // namespace

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double den = 1.0 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

namespace {

// Signed uv angle of corner h (at from(h), in the chart of face(h)).
double corner_angle(const SanitizedMap& map, int h) {
  const Eigen::Vector2d a = map.corner_uv[HalfedgeMesh::next(h)] - map.corner_uv[h];
  const Eigen::Vector2d b = map.corner_uv[HalfedgeMesh::prev(h)] - map.corner_uv[h];
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
}

// Cuts at the interior cones of the marked faces (sector mode): k >= 2 paths of mesh edges from
// each cone to the region boundary, starting at ring edges that split the cone's uv angle
// (4 - q) pi/2 into k about equal sectors, the first at ring corner `offset`; each path continues
// along the straightest edge in 3D until it reaches a vertex on the region boundary, on the mesh
// boundary, on another cut or feature edge, or another cone. Returns false if a path gets stuck.
bool cut_cones(const quantize::IntegerGridMap& igm, const HalfedgeMesh& topo, const SanitizedMap& map,
               const std::vector<char>& in_region, int offset, std::vector<char>& blocked, std::string* why) {
  const int nv = topo.num_vertices();
  const auto& X = igm.mesh.vertices;
  auto on_region_boundary = [&](int v) {
    if (topo.is_boundary_vertex(v)) return true;
    for (int h : topo.vertex_corners(v))
      if (!in_region[HalfedgeMesh::face(h)]) return true;
    return false;
  };
  auto negative_star = [&](int v) {
    int n = 0;
    for (int h : topo.vertex_corners(v)) n += map.face_orientation[HalfedgeMesh::face(h)] < 0;
    return n;
  };
  std::vector<char> stop(nv, 0);  // vertices on blocked edges (features so far)
  for (int e = 0; e < topo.num_edges(); ++e)
    if (blocked[e]) stop[topo.from(topo.edge_h0(e))] = stop[topo.to(topo.edge_h0(e))] = 1;
  std::vector<int> cones;
  for (int v = 0; v < nv; ++v) {
    if (igm.vertex_index_quarters[v] == 0 || topo.is_boundary_vertex(v) || on_region_boundary(v)) continue;
    cones.push_back(v);
    stop[v] = 1;
  }
  for (int c : cones) {
    const std::vector<int> ring = topo.vertex_corners(c);
    const int d = static_cast<int>(ring.size());
    const double total = (4 - igm.vertex_index_quarters[c]) * M_PI / 2;
    const int k = std::max(2, static_cast<int>(std::ceil(total / M_PI - 1e-9)));
    if (d < k) {
      if (why) *why = "cone at vertex " + std::to_string(c) + " has fewer ring edges than sectors";
      return false;
    }
    // Ring corners where the cuts start: the k-subset number `offset` (cyclically) of the ring
    // corners, subsets ordered by (misplaced end vertices, then sector angle imbalance). A vertex
    // is misplaced when negative uv triangles are in its star.
    std::vector<double> at(d + 1, 0.0);  // accumulated angle before ring corner i
    for (int i = 0; i < d; ++i) at[i + 1] = at[i] + corner_angle(map, ring[i]);
    std::vector<std::pair<double, std::vector<int>>> subsets;
    std::vector<int> pick;
    std::function<void(int)> enumerate = [&](int from) {
      if (static_cast<int>(pick.size()) == k) {
        double bad = 0.0, imbalance = 0.0;
        for (int j = 0; j < k; ++j) {
          bad += negative_star(topo.to(ring[pick[j]]));
          const int i0 = pick[j], i1 = pick[(j + 1) % k];
          double sector = at[i1] - at[i0];
          if (j == k - 1) sector += total;
          imbalance = std::max(imbalance, std::abs(sector - total / k));
        }
        subsets.push_back({10.0 * bad + imbalance, pick});
        return;
      }
      for (int i = from; i < d && subsets.size() < 4096; ++i) {
        pick.push_back(i);
        enumerate(i + 1);
        pick.pop_back();
      }
    };
    enumerate(0);
    std::stable_sort(subsets.begin(), subsets.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    const std::vector<int> starts = subsets[offset % subsets.size()].second;
    for (int st : starts) {
      std::vector<int> path = {c};
      int h = ring[st];  // outgoing halfedge c -> first vertex
      while (true) {
        const int e = topo.edge(h);
        if (topo.is_boundary_edge(e) || !in_region[HalfedgeMesh::face(h)] ||
            !in_region[HalfedgeMesh::face(topo.twin(h))]) {
          if (why) *why = "cut from cone " + std::to_string(c) + " leaves the region";
          return false;
        }
        blocked[e] = 1;
        const int w = topo.to(h);
        path.push_back(w);
        if (stop[w] || on_region_boundary(w)) break;
        if (path.size() > 64) {
          if (why) *why = "cut from cone " + std::to_string(c) + " does not reach the region boundary";
          return false;
        }
        // Straightest continuation in 3D among the outgoing halfedges of w to unvisited vertices.
        const Eigen::Vector3d dir = (X.row(w) - X.row(path[path.size() - 2])).transpose().normalized();
        int best = -1;
        double best_cos = -1e300;
        for (int g : topo.vertex_corners(w)) {
          const int x = topo.to(g);
          if (std::find(path.begin(), path.end(), x) != path.end()) continue;
          const double cs = (X.row(x) - X.row(w)).normalized().dot(dir.transpose()) - 4.0 * negative_star(x);
          if (cs > best_cos) best_cos = cs, best = g;
        }
        if (best < 0) {
          if (why) *why = "cut from cone " + std::to_string(c) + " is stuck";
          return false;
        }
        h = best;
      }
      for (int v : path) stop[v] = 1;
    }
  }
  return true;
}

// Finds the fold regions (see fold_repair.h). sectors: also allow interior cones and feature edges
// in the grown region, split into sectors by cut_cones and the feature edges.
bool find_regions(const quantize::IntegerGridMap& igm, const HalfedgeMesh& topo, const SanitizedMap& map,
                  int max_rings, bool sectors, std::vector<char>& in_region, std::vector<char>& blocked,
                  std::vector<Region>& regions, std::string* why) {
  const int nf = topo.num_faces(), nv = topo.num_vertices();
  in_region.assign(nf, 0);
  auto add_ring = [&]() {
    std::vector<char> vmark(nv, 0);
    for (int f = 0; f < nf; ++f)
      if (in_region[f])
        for (int c = 0; c < 3; ++c) vmark[topo.from(3 * f + c)] = 1;
    for (int v = 0; v < nv; ++v)
      if (vmark[v])
        for (int h : topo.vertex_corners(v)) in_region[HalfedgeMesh::face(h)] = 1;
  };
  // A cone cannot be inside a region (no single chart around it): open its star by leaving out one
  // positive face (one not next to a fold if possible), so that it lies on the region boundary.
  auto open_cones = [&]() {
    for (int v = 0; v < nv; ++v) {
      if (igm.vertex_index_quarters[v] == 0 || topo.is_boundary_vertex(v)) continue;
      const std::vector<int> ring = topo.vertex_corners(v);
      bool all = true;
      for (int h : ring) all = all && in_region[HalfedgeMesh::face(h)];
      if (!all) continue;
      int pick = -1;
      for (int h : ring) {
        const int f = HalfedgeMesh::face(h);
        if (map.face_orientation[f] <= 0) continue;
        bool near_fold = false;
        for (int c = 0; c < 3; ++c) {
          const int t = topo.twin(3 * f + c);
          near_fold = near_fold || (t >= 0 && map.face_orientation[HalfedgeMesh::face(t)] < 0);
        }
        if (pick < 0 || !near_fold) pick = f;
        if (!near_fold) break;
      }
      if (pick >= 0) in_region[pick] = 0;
    }
  };
  // Sector mode: a cone touched by the marked faces gets its whole star (then it is cut).
  auto close_cones = [&]() {
    for (int v = 0; v < nv; ++v) {
      if (igm.vertex_index_quarters[v] == 0 || topo.is_boundary_vertex(v)) continue;
      const std::vector<int> ring = topo.vertex_corners(v);
      bool any = false;
      for (int h : ring) any = any || in_region[HalfedgeMesh::face(h)];
      if (any)
        for (int h : ring) in_region[HalfedgeMesh::face(h)] = 1;
    }
  };
  auto adjust = [&]() {
    if (sectors) close_cones();
    else open_cones();
  };
  for (int f = 0; f < nf; ++f) in_region[f] = map.face_orientation[f] < 0;
  add_ring();
  adjust();
  std::string last;
  const int attempts = sectors ? 24 : 1;
  for (int ring = 1; ring <= max_rings; ++ring) {
    std::vector<char> grow(nf, 0);
    bool all_ok = false;
    for (int attempt = 0; attempt < attempts && !all_ok; ++attempt) {
      blocked.assign(topo.num_edges(), 0);
      for (int e = 0; e < topo.num_edges(); ++e) blocked[e] = !igm.edge_feature.empty() && igm.edge_feature[e];
      std::string cut_problem;
      if (sectors && !cut_cones(igm, topo, map, in_region, attempt, blocked, &cut_problem)) {
        last = cut_problem;
        continue;
      }
      // Regions: components of the marked faces; in sector mode not across blocked edges.
      core::UnionFind uf(nf);
      for (int f = 0; f < nf; ++f)
        if (in_region[f])
          for (int c = 0; c < 3; ++c) {
            const int t = topo.twin(3 * f + c);
            if (t < 0 || !in_region[HalfedgeMesh::face(t)]) continue;
            if (sectors && blocked[topo.edge(3 * f + c)]) continue;
            uf.unite(f, HalfedgeMesh::face(t));
          }
      std::map<int, int> id;
      regions.clear();
      for (int f = 0; f < nf; ++f) {
        if (!in_region[f]) continue;
        const int r = uf.find(f);
        if (!id.count(r)) {
          id[r] = static_cast<int>(regions.size());
          regions.push_back({});
        }
        regions[id[r]].faces.push_back(f);
      }
      all_ok = true;
      std::fill(grow.begin(), grow.end(), 0);
      for (Region& R : regions) {
        const std::string problem = check_region(igm, topo, map, blocked, R);
        if (problem.empty()) continue;
        all_ok = false;
        last = "fold region around face " + std::to_string(R.faces[0]) + " (" + std::to_string(R.faces.size()) +
               " faces): " + problem;
        for (int f : R.faces) grow[f] = 1;
      }
    }
    if (all_ok) return true;
    if (ring == max_rings) break;
    bool any_grow = false;
    for (char g : grow) any_grow = any_grow || g;
    if (!any_grow) grow = in_region;  // the cuts failed: grow everything
    // Grow only the regions that failed.
    std::vector<char> keep = in_region;
    in_region = grow;
    add_ring();
    for (int f = 0; f < nf; ++f) in_region[f] = in_region[f] || keep[f];
    adjust();
  }
  if (why) *why = last + " after " + std::to_string(max_rings) + " rings" + (sectors ? " (sectors at cones)" : "");
  return false;
}

}  // namespace

bool repair_fold_regions(const quantize::IntegerGridMap& igm, const HalfedgeMesh& topo, const SanitizedMap& map,
                         int max_rings, FoldRepair& result, std::string* why) {
  const int nf = topo.num_faces(), nv = topo.num_vertices();
  std::vector<char> in_region, blocked;
  std::vector<Region> regions;
  std::string why_plain, why_sectors;
  // First regions that avoid cones and features (one chart each); if that fails, regions split
  // into sectors at cones and along feature edges (fold_repair.h).
  result.sectors = false;
  if (!find_regions(igm, topo, map, max_rings, false, in_region, blocked, regions, &why_plain)) {
    if (!find_regions(igm, topo, map, max_rings, true, in_region, blocked, regions, &why_sectors)) {
      if (why) *why = why_plain + "; " + why_sectors;
      return false;
    }
    result.sectors = true;
  }

  // Assemble the repaired map.
  std::vector<char> dropped(nv, 0);
  for (const Region& R : regions)
    for (int v : R.interior_vertices) dropped[v] = 1;
  std::vector<int> vmap(nv, -1);
  int nv2 = 0;
  result.new_to_old_vertex.clear();
  for (int v = 0; v < nv; ++v)
    if (!dropped[v]) {
      vmap[v] = nv2++;
      result.new_to_old_vertex.push_back(v);
    }
  std::vector<std::array<int, 3>> tris;
  std::vector<int> old_face;  // -1 for new faces
  std::vector<std::array<Eigen::Vector2d, 3>> uvs;
  for (int f = 0; f < nf; ++f) {
    if (in_region[f]) continue;
    tris.push_back({vmap[igm.mesh.triangles(f, 0)], vmap[igm.mesh.triangles(f, 1)], vmap[igm.mesh.triangles(f, 2)]});
    uvs.push_back({map.corner_uv[3 * f], map.corner_uv[3 * f + 1], map.corner_uv[3 * f + 2]});
    old_face.push_back(f);
  }
  result.first_new_face = static_cast<int>(tris.size());
  result.new_face_region.assign(tris.size(), -1);
  result.region_old_faces.clear();
  for (size_t r = 0; r < regions.size(); ++r) {
    const Region& R = regions[r];
    result.region_old_faces.push_back(R.faces);
    for (const auto& e : R.ears) {
      tris.push_back({vmap[R.loop_vertices[e[0]]], vmap[R.loop_vertices[e[1]]], vmap[R.loop_vertices[e[2]]]});
      uvs.push_back({R.loop_uv[e[0]], R.loop_uv[e[1]], R.loop_uv[e[2]]});
      old_face.push_back(-1);
      result.new_face_region.push_back(static_cast<int>(r));
    }
  }
  quantize::IntegerGridMap& out = result.igm;
  out.mesh.vertices.resize(nv2, 3);
  out.vertex_index_quarters.assign(nv2, 0);
  for (int v = 0; v < nv; ++v)
    if (vmap[v] >= 0) {
      out.mesh.vertices.row(vmap[v]) = igm.mesh.vertices.row(v);
      out.vertex_index_quarters[vmap[v]] = igm.vertex_index_quarters[v];
    }
  out.mesh.triangles.resize(static_cast<int>(tris.size()), 3);
  out.corner_uv.assign(3 * tris.size(), Eigen::Vector2d::Zero());
  for (size_t f = 0; f < tris.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      out.mesh.triangles(static_cast<int>(f), c) = tris[f][c];
      out.corner_uv[3 * f + c] = uvs[f][c];
    }
  const HalfedgeMesh topo2(out.mesh.triangles, nv2);
  std::map<std::pair<int, int>, int> region_edges;  // old vertex pair -> old edge, edges of region faces
  for (const Region& R : regions)
    for (int f : R.faces)
      for (int c = 0; c < 3; ++c) {
        const int a = topo.from(3 * f + c), b = topo.to(3 * f + c);
        region_edges[{std::min(a, b), std::max(a, b)}] = topo.edge(3 * f + c);
      }
  out.edge_transition.assign(topo2.num_edges(), {});
  out.edge_feature.assign(topo2.num_edges(), 0);
  for (int e = 0; e < topo2.num_edges(); ++e) {
    const int h0 = topo2.edge_h0(e), h1 = topo2.edge_h1(e);
    const int f0 = HalfedgeMesh::face(h0), f1 = h1 >= 0 ? HalfedgeMesh::face(h1) : -1;
    const int of0 = old_face[f0], of1 = f1 >= 0 ? old_face[f1] : -1;
    if (of0 >= 0 || of1 >= 0) {  // feature flag of the edge as it was in the input map
      const int oh = of0 >= 0 ? 3 * of0 + HalfedgeMesh::corner(h0) : 3 * of1 + HalfedgeMesh::corner(h1);
      const int oe = topo.edge(oh);
      out.edge_feature[e] = topo.is_boundary_edge(oe) || (!igm.edge_feature.empty() && igm.edge_feature[oe]);
    } else {  // between two new faces: a kept edge (feature, cut) of the input map, or a new diagonal
      const int a = result.new_to_old_vertex[topo2.from(h0)], b = result.new_to_old_vertex[topo2.to(h0)];
      const auto it = region_edges.find({std::min(a, b), std::max(a, b)});
      if (it != region_edges.end() && !igm.edge_feature.empty()) out.edge_feature[e] = igm.edge_feature[it->second];
    }
    if (h1 < 0) {
      out.edge_feature[e] = 1;
      continue;
    }
    if (of0 >= 0 && of1 >= 0) {
      out.edge_transition[e] = transition_across(igm, topo, 3 * of0 + HalfedgeMesh::corner(h0));
      continue;
    }
    // Next to a new face: from the uvs (they are exactly related by an integer transition).
    const Eigen::Vector2d l0 = out.corner_uv[h0], l1 = out.corner_uv[HalfedgeMesh::next(h0)];
    const Eigen::Vector2d r0 = out.corner_uv[HalfedgeMesh::next(h1)], r1 = out.corner_uv[h1];
    const std::complex<double> ratio =
        std::complex<double>(r1.x() - r0.x(), r1.y() - r0.y()) / std::complex<double>(l1.x() - l0.x(), l1.y() - l0.y());
    const int r = mod4(static_cast<int>(std::lround(std::arg(ratio) / (M_PI / 2))));
    const Eigen::Vector2d t = r0 - rotate(l0, r);
    const GridTransition tf{r, std::llround(t.x()), std::llround(t.y())};
    if (!((apply(tf, l0) - r0).norm() <= 1e-9 && (apply(tf, l1) - r1).norm() <= 1e-9)) {
      if (why) *why = "re-triangulated fold region: no integer transition across a new edge";
      return false;
    }
    out.edge_transition[e] = tf;
  }
  int dropped_count = 0;
  for (char d : dropped) dropped_count += d;
  result.num_dropped_vertices = dropped_count;
  int replaced = 0;
  for (const auto& r : result.region_old_faces) replaced += static_cast<int>(r.size());
  result.summary = std::to_string(regions.size()) + (result.sectors ? " fold regions (sectors at cones / features)" : " fold regions") + " re-triangulated (" + std::to_string(replaced) +
                   " faces -> " + std::to_string(tris.size() - result.first_new_face) + ", " +
                   std::to_string(dropped_count) + " interior vertices dropped)";
  return true;
}

}  // namespace rsp::extract
