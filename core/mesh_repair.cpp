// Repairs with plain arrays (like core/validate.cpp: the inputs here are the ones a halfedge
// structure cannot be built from).
#include "core/union_find.h"
#include "core/mesh_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "core/error.h"

namespace rsp::core {
namespace {


// Undirected edges as runs of halfedges h = 3f + c (corner c -> c+1), sorted by (lo, hi, h).
struct Edges {
  struct Rec {
    int lo, hi, h;
    bool operator<(const Rec& o) const { return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : h < o.h; }
  };
  std::vector<Rec> rec;
  std::vector<int> begin;  // run starts, sentinel at the end
  int count() const { return static_cast<int>(begin.size()) - 1; }
  int size(int e) const { return begin[e + 1] - begin[e]; }
};

Edges build_edges(const MatX3i& T) {
  const int F = static_cast<int>(T.rows());
  Edges E;
  E.rec.resize(static_cast<size_t>(3 * F));
  for (int f = 0; f < F; ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = T(f, c), b = T(f, (c + 1) % 3);
      E.rec[3 * f + c] = {std::min(a, b), std::max(a, b), 3 * f + c};
    }
  std::sort(E.rec.begin(), E.rec.end());
  for (int i = 0; i < 3 * F; ++i)
    if (i == 0 || E.rec[i].lo != E.rec[i - 1].lo || E.rec[i].hi != E.rec[i - 1].hi) E.begin.push_back(i);
  E.begin.push_back(3 * F);
  return E;
}

// Indices in range and no face repeating a vertex.
bool faces_well_formed(const Mesh& mesh) {
  const MatX3i& T = mesh.triangles;
  const int V = mesh.num_vertices();
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int c = 0; c < 3; ++c)
      if (T(f, c) < 0 || T(f, c) >= V) return false;
    if (T(f, 0) == T(f, 1) || T(f, 1) == T(f, 2) || T(f, 2) == T(f, 0)) return false;
  }
  return true;
}

// At most two faces per edge and no two faces on the same vertex set.
bool edges_manifold_no_duplicates(const Mesh& mesh, const Edges& E) {
  for (int e = 0; e < E.count(); ++e)
    if (E.size(e) > 2) return false;
  std::vector<std::array<int, 3>> keys(static_cast<size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    keys[f] = {mesh.triangles(f, 0), mesh.triangles(f, 1), mesh.triangles(f, 2)};
    std::sort(keys[f].begin(), keys[f].end());
  }
  std::sort(keys.begin(), keys.end());
  return std::adjacent_find(keys.begin(), keys.end()) == keys.end();
}

int from_vertex(const MatX3i& T, int h) { return T(h / 3, h % 3); }

}  // namespace

WeldReport weld_open_edge_vertices(Mesh& mesh, double relative) {
  WeldReport rep;
  if (!(relative > 0) || mesh.num_faces() == 0 || !faces_well_formed(mesh)) return rep;
  const int V = mesh.num_vertices();
  const MatX3i& T = mesh.triangles;
  const Edges E = build_edges(T);
  std::vector<char> open(static_cast<size_t>(V), 0);
  for (int e = 0; e < E.count(); ++e)
    if (E.size(e) == 1) open[E.rec[E.begin[e]].lo] = open[E.rec[E.begin[e]].hi] = 1;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      lo = lo.cwiseMin(mesh.vertices.row(T(f, c)).transpose());
      hi = hi.cwiseMax(mesh.vertices.row(T(f, c)).transpose());
    }
  const double tol = relative * (hi - lo).norm();
  rep.tolerance = tol;
  if (!(tol > 0) || !std::isfinite(tol)) return rep;

  // Hash grid with cell size tol: a partner within tol is in one of the 27 neighbouring cells.
  struct KeyHash {
    size_t operator()(const std::array<long long, 3>& k) const {
      return static_cast<size_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<long long, 3>, std::vector<int>, KeyHash> grid;
  auto cell = [&](int v) {
    std::array<long long, 3> k;
    for (int d = 0; d < 3; ++d) k[d] = static_cast<long long>(std::floor((mesh.vertices(v, d) - lo[d]) / tol));
    return k;
  };
  UnionFind uf(V);
  for (int v = 0; v < V; ++v) {
    if (!open[v] || !mesh.vertices.row(v).allFinite()) continue;
    const auto k = cell(v);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (int w : it->second)
            if ((mesh.vertices.row(v) - mesh.vertices.row(w)).norm() <= tol) uf.unite(v, w);
        }
    grid[k].push_back(v);
  }
  std::vector<int> target(static_cast<size_t>(V));
  for (int v = 0; v < V; ++v) {
    target[v] = uf.find(v);
    if (target[v] != v) ++rep.vertices_merged;
  }
  if (rep.vertices_merged == 0) return rep;
  // Merged vertices stay in the array (unreferenced; validate_mesh removes them and keeps order).
  std::vector<int> kept;
  kept.reserve(static_cast<size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int c = 0; c < 3; ++c) mesh.triangles(f, c) = target[mesh.triangles(f, c)];
    if (mesh.triangles(f, 0) == mesh.triangles(f, 1) || mesh.triangles(f, 1) == mesh.triangles(f, 2) ||
        mesh.triangles(f, 2) == mesh.triangles(f, 0)) {
      ++rep.faces_collapsed;
    } else {
      kept.push_back(f);
    }
  }
  if (rep.faces_collapsed > 0) {
    MatX3i t(static_cast<Eigen::Index>(kept.size()), 3);
    for (size_t i = 0; i < kept.size(); ++i) t.row(static_cast<Eigen::Index>(i)) = mesh.triangles.row(kept[i]);
    mesh.triangles.swap(t);
  }
  return rep;
}

int remove_collapsed_faces(Mesh& mesh) {
  std::vector<int> kept;
  const MatX3i& T = mesh.triangles;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (T(f, 0) != T(f, 1) && T(f, 1) != T(f, 2) && T(f, 2) != T(f, 0)) kept.push_back(f);
  const int removed = mesh.num_faces() - static_cast<int>(kept.size());
  if (removed == 0) return 0;
  MatX3i t(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i) t.row(static_cast<Eigen::Index>(i)) = T.row(kept[i]);
  mesh.triangles.swap(t);
  return removed;
}

OrientReport orient_consistently(Mesh& mesh) {
  OrientReport rep;
  if (mesh.num_faces() == 0 || !faces_well_formed(mesh)) { rep.skipped = true; return rep; }
  MatX3i& T = mesh.triangles;
  const int F = mesh.num_faces();
  const Edges E = build_edges(T);
  if (!edges_manifold_no_duplicates(mesh, E)) { rep.skipped = true; return rep; }
  // Neighbours across interior edges with a flag: 1 when both faces traverse the edge the same way
  // (then exactly one of them must be flipped).
  std::vector<std::vector<std::array<int, 3>>> adj(static_cast<size_t>(F));  // {neighbour, same, edge}
  for (int e = 0; e < E.count(); ++e) {
    if (E.size(e) != 2) continue;
    const int h1 = E.rec[E.begin[e]].h, h2 = E.rec[E.begin[e] + 1].h;
    const int same = from_vertex(T, h1) == from_vertex(T, h2) ? 1 : 0;
    adj[h1 / 3].push_back({h2 / 3, same, e});
    adj[h2 / 3].push_back({h1 / 3, same, e});
  }
  std::vector<int> flip(static_cast<size_t>(F), -1);
  int component = 0;
  for (int seed = 0; seed < F; ++seed) {
    if (flip[seed] >= 0) continue;
    std::vector<int> members{seed};
    flip[seed] = 0;
    std::queue<int> q;
    q.push(seed);
    while (!q.empty()) {
      const int f = q.front();
      q.pop();
      for (const auto& [g, same, e] : adj[f]) {
        const int want = flip[f] ^ same;
        if (flip[g] < 0) {
          flip[g] = want;
          members.push_back(g);
          q.push(g);
        } else if (flip[g] != want) {
          const auto& r = E.rec[E.begin[e]];
          throw Error(ErrorCode::bad_input_data,
                      "non-orientable surface: connected component " + std::to_string(component) +
                          " (containing face " + std::to_string(seed) + ") cannot be oriented consistently; "
                          "the orientation conflict closes at edge " + std::to_string(r.lo) + "-" +
                          std::to_string(r.hi) + " between faces " + std::to_string(f) + " and " +
                          std::to_string(g) + " (a Moebius strip or Klein bottle; 0-based ids)");
        }
      }
    }
    long long flipped = 0;
    for (int f : members) flipped += flip[f];
    if (2 * flipped > static_cast<long long>(members.size()))  // keep the majority's orientation
      for (int f : members) flip[f] ^= 1;
    int n = 0;
    for (int f : members)
      if (flip[f]) { std::swap(T(f, 1), T(f, 2)); ++n; }
    rep.faces_flipped += n;
    if (n) ++rep.components_changed;
    ++component;
  }
  return rep;
}

SplitReport split_nonmanifold_vertices(Mesh& mesh) {
  SplitReport rep;
  if (mesh.num_faces() == 0 || !faces_well_formed(mesh)) { rep.skipped = true; return rep; }
  const MatX3i& T = mesh.triangles;
  const int F = mesh.num_faces();
  const Edges E = build_edges(T);
  if (!edges_manifold_no_duplicates(mesh, E)) { rep.skipped = true; return rep; }
  // Corners at one vertex joined across interior edges (as in validate_mesh step 9).
  UnionFind corners(3 * F);
  for (int e = 0; e < E.count(); ++e) {
    if (E.size(e) != 2) continue;
    const int h1 = E.rec[E.begin[e]].h, h2 = E.rec[E.begin[e] + 1].h;
    if (from_vertex(T, h1) == from_vertex(T, h2)) { rep.skipped = true; return rep; }  // not oriented
    const int n1 = 3 * (h1 / 3) + (h1 % 3 + 1) % 3, n2 = 3 * (h2 / 3) + (h2 % 3 + 1) % 3;
    corners.unite(h1, n2);
    corners.unite(n1, h2);
  }
  // Per vertex: the fan roots in order of their lowest corner; the first keeps the id.
  std::vector<std::pair<int, int>> vr(static_cast<size_t>(3 * F));  // (vertex, root); root = lowest corner
  for (int h = 0; h < 3 * F; ++h) vr[h] = {from_vertex(T, h), corners.find(h)};
  std::sort(vr.begin(), vr.end());
  vr.erase(std::unique(vr.begin(), vr.end()), vr.end());
  std::unordered_map<int, int> new_id;  // fan root -> new vertex id
  int next = mesh.num_vertices();
  std::vector<int> sources;
  for (size_t i = 0; i < vr.size();) {
    size_t j = i;
    while (j < vr.size() && vr[j].first == vr[i].first) ++j;
    if (j - i > 1) {
      rep.split_vertex_ids.push_back(vr[i].first);
      for (size_t k = i + 1; k < j; ++k) {
        new_id[vr[k].second] = next++;
        sources.push_back(vr[i].first);
      }
    }
    i = j;
  }
  if (sources.empty()) return rep;
  rep.vertices_split = static_cast<int>(rep.split_vertex_ids.size());
  rep.vertices_added = static_cast<int>(sources.size());
  MatX3d X(next, 3);
  X.topRows(mesh.num_vertices()) = mesh.vertices;
  for (size_t k = 0; k < sources.size(); ++k)
    X.row(mesh.num_vertices() + static_cast<Eigen::Index>(k)) = mesh.vertices.row(sources[k]);
  for (int h = 0; h < 3 * F; ++h) {
    auto it = new_id.find(corners.find(h));
    if (it != new_id.end()) mesh.triangles(h / 3, h % 3) = it->second;
  }
  mesh.vertices.swap(X);
  return rep;
}

std::vector<int> face_components(const Mesh& mesh, int* num_components) {
  const int F = mesh.num_faces();
  UnionFind uf(F);
  const Edges E = build_edges(mesh.triangles);
  for (int e = 0; e < E.count(); ++e)
    for (int i = E.begin[e] + 1; i < E.begin[e + 1]; ++i) uf.unite(E.rec[E.begin[e]].h / 3, E.rec[i].h / 3);
  std::vector<int> comp(static_cast<size_t>(F)), id_of_root(static_cast<size_t>(F), -1);
  int C = 0;
  for (int f = 0; f < F; ++f) {
    const int r = uf.find(f);
    if (id_of_root[r] < 0) id_of_root[r] = C++;
    comp[f] = id_of_root[r];
  }
  if (num_components) *num_components = C;
  return comp;
}

}  // namespace rsp::core
