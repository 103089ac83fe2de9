// Mesh validation with plain arrays and sorting (independent of core/halfedge.h on purpose: it must
// diagnose exactly the inputs the halfedge structure cannot be built from).
#include "core/union_find.h"
#include "core/validate.h"

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.h"

namespace rsp::core {
namespace {

constexpr const char* kIds = " (0-based ids)";

[[noreturn]] void reject(const std::string& msg) { throw Error(ErrorCode::bad_input_data, msg); }

std::string more(int count, const char* what) {
  return count > 1 ? "; " + std::to_string(count) + " " + what + " in total" : std::string();
}

std::string tri_str(const MatX3i& t, int f) {
  return "(" + std::to_string(t(f, 0)) + ", " + std::to_string(t(f, 1)) + ", " + std::to_string(t(f, 2)) + ")";
}


// One halfedge h = 3f + c (corner c to c+1) keyed by its undirected edge.
struct EdgeRecord {
  int lo, hi, h;
  bool operator<(const EdgeRecord& o) const {
    return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : h < o.h;
  }
};

}  // namespace

ValidationReport validate_mesh(Mesh& mesh, const ValidationOptions& options) {
  ValidationReport rep;
  const MatX3i& T = mesh.triangles;
  const int V = mesh.num_vertices();
  const int F = mesh.num_faces();

  // 1. empty mesh
  if (F == 0) reject("empty mesh: no faces (" + std::to_string(V) + " vertices)");

  // 2. index range, 3. a face repeating a vertex
  {
    int bad = 0, first = -1, first_v = 0;
    for (int f = 0; f < F; ++f)
      for (int c = 0; c < 3; ++c)
        if (T(f, c) < 0 || T(f, c) >= V) {
          if (bad++ == 0) { first = f; first_v = T(f, c); }
        }
    if (bad)
      reject("vertex index out of range: face " + std::to_string(first) + " references vertex " +
             std::to_string(first_v) + " but the mesh has " + std::to_string(V) + " vertices" + kIds +
             more(bad, "out-of-range indices"));
    int rep_count = 0;
    for (int f = 0; f < F; ++f)
      if (T(f, 0) == T(f, 1) || T(f, 1) == T(f, 2) || T(f, 2) == T(f, 0)) {
        if (rep_count++ == 0) first = f;
      }
    if (rep_count) {
      const int v = T(first, 0) == T(first, 1) || T(first, 0) == T(first, 2) ? T(first, 0) : T(first, 1);
      reject("face " + std::to_string(first) + " repeats vertex " + std::to_string(v) + ": vertices " +
             tri_str(T, first) + kIds + more(rep_count, "faces with a repeated vertex"));
    }
  }

  std::vector<char> referenced(static_cast<size_t>(V), 0);
  for (int f = 0; f < F; ++f)
    for (int c = 0; c < 3; ++c) referenced[T(f, c)] = 1;

  // 4. non-finite coordinates (of vertices some face uses)
  {
    int bad = 0, first = -1;
    for (int v = 0; v < V; ++v)
      if (referenced[v] && !mesh.vertices.row(v).allFinite()) {
        if (bad++ == 0) first = v;
      }
    if (bad) {
      std::ostringstream os;
      os.precision(17);
      os << "non-finite coordinate: vertex " << first << " is (" << mesh.vertices(first, 0) << ", "
         << mesh.vertices(first, 1) << ", " << mesh.vertices(first, 2) << ")" << kIds
         << more(bad, "vertices with non-finite coordinates");
      reject(os.str());
    }
  }

  // 5. degenerate triangles: area below degenerate_area_relative * (bbox diagonal)^2
  {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int v = 0; v < V; ++v)
      if (referenced[v]) {
        lo = lo.cwiseMin(mesh.vertices.row(v).transpose());
        hi = hi.cwiseMax(mesh.vertices.row(v).transpose());
      }
    const double diag = (hi - lo).norm();
    const double tol = options.degenerate_area_relative * diag * diag;
    int bad = 0, first = -1;
    double first_area = 0;
    for (int f = 0; f < F; ++f) {
      const Vec3 a = mesh.vertices.row(T(f, 0)).transpose();
      const Vec3 b = mesh.vertices.row(T(f, 1)).transpose();
      const Vec3 c = mesh.vertices.row(T(f, 2)).transpose();
      const double area = 0.5 * (b - a).cross(c - a).norm();
      if (!(area > tol)) {
        if (bad++ == 0) { first = f; first_area = area; }
      }
    }
    if (bad) {
      std::ostringstream os;
      os << bad << " degenerate (zero-area) triangle" << (bad > 1 ? "s" : "") << ": first is face " << first
         << " with vertices " << tri_str(T, first) << kIds << ", area " << first_area
         << " <= tolerance " << tol << " (degenerate_area_relative " << options.degenerate_area_relative
         << " * bbox diagonal^2)";
      reject(os.str());
    }
  }

  // 6. duplicate faces (same vertex set, either orientation)
  {
    std::vector<std::pair<std::array<int, 3>, int>> keys(static_cast<size_t>(F));
    for (int f = 0; f < F; ++f) {
      std::array<int, 3> k{T(f, 0), T(f, 1), T(f, 2)};
      std::sort(k.begin(), k.end());
      keys[f] = {k, f};
    }
    std::sort(keys.begin(), keys.end());
    int bad = 0, f1 = -1, f2 = -1;
    for (int i = 1; i < F; ++i)
      if (keys[i].first == keys[i - 1].first) {
        if (bad++ == 0) { f1 = keys[i - 1].second; f2 = keys[i].second; }
      }
    if (bad)
      reject("duplicate faces: faces " + std::to_string(f1) + " and " + std::to_string(f2) +
             " use the same vertices " + tri_str(T, f1) + " and " + tri_str(T, f2) + kIds +
             more(bad, "duplicate faces"));
  }

  // Undirected edges as sorted runs of halfedges.
  std::vector<EdgeRecord> rec(static_cast<size_t>(3 * F));
  for (int f = 0; f < F; ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = T(f, c), b = T(f, (c + 1) % 3);
      rec[3 * f + c] = {std::min(a, b), std::max(a, b), 3 * f + c};
    }
  std::sort(rec.begin(), rec.end());
  std::vector<int> run_begin;  // start of each undirected edge's run; sentinel at the end
  for (int i = 0; i < 3 * F; ++i)
    if (i == 0 || rec[i].lo != rec[i - 1].lo || rec[i].hi != rec[i - 1].hi) run_begin.push_back(i);
  run_begin.push_back(3 * F);
  const int E = static_cast<int>(run_begin.size()) - 1;
  auto from_vertex = [&](int h) { return T(h / 3, h % 3); };

  // 7. non-manifold edges (more than two faces)
  {
    int bad = 0, first = -1;
    for (int e = 0; e < E; ++e)
      if (run_begin[e + 1] - run_begin[e] > 2) {
        if (bad++ == 0) first = e;
      }
    if (bad) {
      const int b = run_begin[first], n = run_begin[first + 1] - b;
      std::string faces;
      for (int i = 0; i < n; ++i) faces += (i ? ", " : "") + std::to_string(rec[b + i].h / 3);
      reject("non-manifold edge between vertices " + std::to_string(rec[b].lo) + " and " +
             std::to_string(rec[b].hi) + ": shared by " + std::to_string(n) + " faces (" + faces + ")" + kIds +
             more(bad, "non-manifold edges"));
    }
  }

  // 8. orientation: the two halfedges of an interior edge must run in opposite directions
  {
    int bad = 0, first = -1;
    for (int e = 0; e < E; ++e)
      if (run_begin[e + 1] - run_begin[e] == 2 &&
          from_vertex(rec[run_begin[e]].h) == from_vertex(rec[run_begin[e] + 1].h)) {
        if (bad++ == 0) first = e;
      }
    if (bad) {
      const int h1 = rec[run_begin[first]].h, h2 = rec[run_begin[first] + 1].h;
      const int a = from_vertex(h1), b = a == rec[run_begin[first]].lo ? rec[run_begin[first]].hi
                                                                        : rec[run_begin[first]].lo;
      reject("inconsistent orientation: faces " + std::to_string(h1 / 3) + " and " + std::to_string(h2 / 3) +
             " both traverse edge " + std::to_string(a) + " -> " + std::to_string(b) +
             " in the same direction (a flipped face, or a non-orientable surface)" + kIds +
             more(bad, "inconsistently oriented edges"));
    }
  }

  // 9. non-manifold vertices: corners at a vertex joined across interior edges must form one fan
  UnionFind corners(3 * F);
  UnionFind faces(F);
  int boundary_edges = 0;
  for (int e = 0; e < E; ++e) {
    const int n = run_begin[e + 1] - run_begin[e];
    if (n == 1) { ++boundary_edges; continue; }
    const int h1 = rec[run_begin[e]].h, h2 = rec[run_begin[e] + 1].h;  // h1: a->b, h2: b->a
    const int n1 = 3 * (h1 / 3) + (h1 % 3 + 1) % 3, n2 = 3 * (h2 / 3) + (h2 % 3 + 1) % 3;
    corners.unite(h1, n2);  // both corners at a
    corners.unite(n1, h2);  // both corners at b
    faces.unite(h1 / 3, h2 / 3);
  }
  {
    std::vector<std::pair<int, int>> vertex_root(static_cast<size_t>(3 * F));
    for (int h = 0; h < 3 * F; ++h) vertex_root[h] = {from_vertex(h), corners.find(h)};
    std::sort(vertex_root.begin(), vertex_root.end());
    vertex_root.erase(std::unique(vertex_root.begin(), vertex_root.end()), vertex_root.end());
    int bad = 0, first = -1, first_fans = 0;
    for (size_t i = 0; i < vertex_root.size();) {
      size_t j = i;
      while (j < vertex_root.size() && vertex_root[j].first == vertex_root[i].first) ++j;
      if (j - i > 1) {
        if (bad++ == 0) { first = vertex_root[i].first; first_fans = static_cast<int>(j - i); }
      }
      i = j;
    }
    if (bad)
      reject("non-manifold vertex " + std::to_string(first) + ": its faces form " + std::to_string(first_fans) +
             " separate fans (surfaces touching at a single vertex)" + kIds + more(bad, "non-manifold vertices"));
  }

  // 10. connected components (over shared edges; equal to vertex-connectivity once vertices are manifold)
  std::vector<int> comp_of_root(static_cast<size_t>(F), -1), face_comp(static_cast<size_t>(F));
  int C = 0;
  for (int f = 0; f < F; ++f) {
    const int r = faces.find(f);
    if (comp_of_root[r] < 0) comp_of_root[r] = C++;
    face_comp[f] = comp_of_root[r];
  }
  std::vector<int> comp_F(C, 0), comp_V(C, 0), comp_E(C, 0), comp_B(C, 0);
  for (int f = 0; f < F; ++f) ++comp_F[face_comp[f]];
  if (C > 1) {
    std::vector<int> sizes = comp_F;
    std::sort(sizes.rbegin(), sizes.rend());
    std::string largest;
    for (int i = 0; i < std::min(C, 5); ++i) largest += (i ? ", " : "") + std::to_string(sizes[i]);
    const std::string what = "mesh has " + std::to_string(C) + " connected components (face counts of the largest: " +
                             largest + (C > 5 ? ", ..." : "") + ")";
    if (!options.allow_multiple_components)
      reject(what + "; remove the extra pieces or set allow_multiple_components");
    rep.warnings.push_back(what);
  }

  // Statistics: V, E, F, boundary loops, chi, genus (summed over components).
  std::vector<int> vertex_comp(static_cast<size_t>(V), -1);
  for (int f = 0; f < F; ++f)
    for (int c = 0; c < 3; ++c) vertex_comp[T(f, c)] = face_comp[f];
  int Vref = 0;
  for (int v = 0; v < V; ++v)
    if (vertex_comp[v] >= 0) { ++Vref; ++comp_V[vertex_comp[v]]; }
  std::vector<int> boundary_next(static_cast<size_t>(V), -1);  // boundary halfedge a->b: next[a] = b
  for (int e = 0; e < E; ++e) {
    const int h = rec[run_begin[e]].h;
    ++comp_E[face_comp[h / 3]];
    if (run_begin[e + 1] - run_begin[e] == 1) boundary_next[from_vertex(h)] = T(h / 3, (h % 3 + 1) % 3);
  }
  int loops = 0;
  std::vector<char> seen(static_cast<size_t>(V), 0);
  for (int v = 0; v < V; ++v) {
    if (boundary_next[v] < 0 || seen[v]) continue;
    ++loops;
    ++comp_B[vertex_comp[v]];
    for (int w = v; w >= 0 && !seen[w]; w = boundary_next[w]) seen[w] = 1;
  }
  int genus = 0;
  for (int c = 0; c < C; ++c) genus += (2 - (comp_V[c] - comp_E[c] + comp_F[c]) - comp_B[c]) / 2;

  rep.num_vertices = Vref;
  rep.num_faces = F;
  rep.num_edges = E;
  rep.num_boundary_loops = loops;
  rep.num_components = C;
  rep.euler_characteristic = Vref - E + F;
  rep.genus = genus;

  // Unreferenced vertices: removed (ids of the others shift down, order kept) or just reported.
  const int unreferenced = V - Vref;
  if (unreferenced > 0) {
    if (options.remove_unreferenced_vertices) {
      std::vector<int> remap(static_cast<size_t>(V), -1);
      MatX3d kept(Vref, 3);
      int n = 0;
      for (int v = 0; v < V; ++v)
        if (vertex_comp[v] >= 0) { remap[v] = n; kept.row(n++) = mesh.vertices.row(v); }
      for (int f = 0; f < F; ++f)
        for (int c = 0; c < 3; ++c) mesh.triangles(f, c) = remap[mesh.triangles(f, c)];
      mesh.vertices.swap(kept);
      rep.unreferenced_vertices_removed = unreferenced;
      rep.warnings.push_back("removed " + std::to_string(unreferenced) + " unreferenced vertices");
    } else {
      rep.warnings.push_back(std::to_string(unreferenced) + " unreferenced vertices kept");
    }
  }
  return rep;
}

}  // namespace rsp::core
