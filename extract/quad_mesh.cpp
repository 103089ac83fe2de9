#include "extract/quad_mesh.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"

namespace rsp::extract {
namespace {

using core::Error;
using core::ErrorCode;

std::vector<std::vector<int>> as_faces(const QuadMesh& m) {
  std::vector<std::vector<int>> faces;
  faces.reserve(m.quads.size());
  for (const auto& q : m.quads) faces.emplace_back(q.begin(), q.end());
  return faces;
}

}  // namespace

std::string QuadMeshCheck::summary() const {
  std::ostringstream os;
  os << "V=" << num_vertices << " E=" << num_edges << " F=" << num_faces << " chi=" << euler_characteristic
     << " boundary_loops=" << num_boundary_loops;
  if (num_non_quads) os << " non_quads=" << num_non_quads;
  if (num_repeated_vertex) os << " faces_with_repeated_vertex=" << num_repeated_vertex;
  if (num_non_manifold_edges) os << " non_manifold_edges=" << num_non_manifold_edges;
  if (num_orientation_conflicts) os << " orientation_conflicts=" << num_orientation_conflicts;
  if (num_non_manifold_vertices) os << " non_manifold_vertices=" << num_non_manifold_vertices;
  if (num_duplicate_faces) os << " duplicate_faces=" << num_duplicate_faces;
  if (num_isolated_vertices) os << " isolated_vertices=" << num_isolated_vertices;
  return os.str();
}

std::vector<std::vector<int>> boundary_vertex_loops(const std::vector<std::vector<int>>& faces) {
  std::set<std::pair<int, int>> directed;
  for (const auto& f : faces)
    for (size_t i = 0; i < f.size(); ++i) directed.insert({f[i], f[(i + 1) % f.size()]});
  std::map<int, std::vector<int>> out;
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a})) out[a].push_back(b);
  std::set<std::pair<int, int>> seen;
  std::vector<std::vector<int>> loops;
  for (const auto& [a0, outs] : out)
    for (int b0 : outs) {
      if (seen.count({a0, b0})) continue;
      std::vector<int> loop;
      int a = a0, b = b0;
      while (!seen.count({a, b})) {
        seen.insert({a, b});
        loop.push_back(a);
        auto it = out.find(b);
        if (it == out.end()) break;
        a = b;
        b = it->second.front();
      }
      loops.push_back(std::move(loop));
    }
  return loops;
}

QuadMeshCheck check_polygon_mesh(int nv, const std::vector<std::vector<int>>& faces) {
  QuadMeshCheck c;
  c.num_faces = static_cast<int>(faces.size());
  c.valence.assign(nv, 0);
  c.on_boundary.assign(nv, 0);
  std::map<std::pair<int, int>, int> directed;            // (a, b) -> face count
  std::map<std::pair<int, int>, int> undirected;          // (min, max) -> face count
  std::set<std::vector<int>> canonical;
  std::vector<char> used(nv, 0);
  for (const auto& f : faces) {
    const int n = static_cast<int>(f.size());
    if (n != 4) ++c.num_non_quads;
    std::vector<int> sorted = f;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) ++c.num_repeated_vertex;
    if (!canonical.insert(sorted).second) ++c.num_duplicate_faces;
    for (int i = 0; i < n; ++i) {
      const int a = f[i], b = f[(i + 1) % n];
      if (a < 0 || a >= nv) throw Error(ErrorCode::internal, "quad mesh face references vertex out of range");
      used[a] = 1;
      if (++directed[{a, b}] == 2) ++c.num_orientation_conflicts;
      if (++undirected[{std::min(a, b), std::max(a, b)}] == 3) ++c.num_non_manifold_edges;
    }
  }
  c.num_edges = static_cast<int>(undirected.size());
  for (const auto& [e, count] : undirected) {
    ++c.valence[e.first];
    ++c.valence[e.second];
  }
  // Boundary halfedges: directed (a, b) whose reverse is unused. Walk loops; detect fans per vertex.
  std::map<int, std::vector<int>> boundary_out;  // a -> list of b
  int num_boundary_halfedges = 0;
  for (const auto& [e, count] : directed)
    if (!directed.count({e.second, e.first})) {
      boundary_out[e.first].push_back(e.second);
      c.on_boundary[e.first] = c.on_boundary[e.second] = 1;
      ++num_boundary_halfedges;
    }
  // Vertex manifoldness: faces around a vertex form one fan, i.e. the corner graph (corners linked
  // through shared edges) is connected and has at most one boundary gap.
  {
    std::vector<std::vector<std::pair<int, int>>> corners(nv);  // per vertex: (prev, next) of each corner
    for (const auto& f : faces) {
      const int n = static_cast<int>(f.size());
      for (int i = 0; i < n; ++i) corners[f[i]].push_back({f[(i + n - 1) % n], f[(i + 1) % n]});
    }
    for (int v = 0; v < nv; ++v) {
      if (!used[v]) continue;
      const auto& cs = corners[v];
      const int m = static_cast<int>(cs.size());
      std::vector<int> parent(m);
      for (int i = 0; i < m; ++i) parent[i] = i;
      std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
      std::map<int, int> by_next;  // corner whose next neighbour is w
      for (int i = 0; i < m; ++i) by_next[cs[i].second] = i;
      for (int i = 0; i < m; ++i) {
        auto it = by_next.find(cs[i].first);  // corner i's prev edge (v, prev) is the next edge of another corner
        if (it != by_next.end()) parent[find(i)] = find(it->second);
      }
      int fans = 0;
      for (int i = 0; i < m; ++i) fans += find(i) == i;
      const int gaps = boundary_out.count(v) ? static_cast<int>(boundary_out[v].size()) : 0;
      if (fans > 1 || gaps > 1) ++c.num_non_manifold_vertices;
    }
  }
  // Boundary loops (well defined when each boundary vertex has one outgoing boundary halfedge).
  {
    std::set<std::pair<int, int>> seen;
    for (const auto& [a, outs] : boundary_out)
      for (int b : outs) {
        if (seen.count({a, b})) continue;
        ++c.num_boundary_loops;
        int x = a, y = b;
        for (int guard = 0; guard <= num_boundary_halfedges && !seen.count({x, y}); ++guard) {
          seen.insert({x, y});
          auto it = boundary_out.find(y);
          if (it == boundary_out.end()) break;
          x = y;
          y = it->second.front();
        }
      }
  }
  int used_count = 0;
  for (int v = 0; v < nv; ++v) used_count += used[v];
  c.num_vertices = used_count;
  c.num_isolated_vertices = nv - used_count;
  c.euler_characteristic = c.num_vertices - c.num_edges + c.num_faces;
  return c;
}

QuadMeshCheck check_quad_mesh(const QuadMesh& mesh) { return check_polygon_mesh(mesh.num_vertices(), as_faces(mesh)); }

void write_polygon_obj(const std::string& path, const core::MatX3d& vertices,
                       const std::vector<std::vector<int>>& faces) {
  FILE* fp = std::fopen(path.c_str(), "w");
  if (!fp) throw Error(ErrorCode::io, "cannot write " + path);
  for (int i = 0; i < vertices.rows(); ++i)
    std::fprintf(fp, "v %.17g %.17g %.17g\n", vertices(i, 0), vertices(i, 1), vertices(i, 2));
  for (const auto& f : faces) {
    std::fprintf(fp, "f");
    for (int v : f) std::fprintf(fp, " %d", v + 1);
    std::fprintf(fp, "\n");
  }
  if (std::fclose(fp) != 0) throw Error(ErrorCode::io, "cannot write " + path);
}

void write_quad_obj(const std::string& path, const QuadMesh& mesh) {
  FILE* fp = std::fopen(path.c_str(), "w");
  if (!fp) throw Error(ErrorCode::io, "cannot write " + path);
  for (int i = 0; i < mesh.num_vertices(); ++i)
    std::fprintf(fp, "v %.17g %.17g %.17g\n", mesh.vertices(i, 0), mesh.vertices(i, 1), mesh.vertices(i, 2));
  for (const auto& q : mesh.quads) std::fprintf(fp, "f %d %d %d %d\n", q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1);
  for (const auto& e : mesh.feature_edges) std::fprintf(fp, "l %d %d\n", e[0] + 1, e[1] + 1);
  if (std::fclose(fp) != 0) throw Error(ErrorCode::io, "cannot write " + path);
}

void write_quad_ply(const std::string& path, const QuadMesh& mesh) {
  FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp) throw Error(ErrorCode::io, "cannot write " + path);
  std::fprintf(fp,
               "ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
               "property double z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n",
               mesh.num_vertices(), mesh.num_quads());
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    const double xyz[3] = {mesh.vertices(i, 0), mesh.vertices(i, 1), mesh.vertices(i, 2)};
    std::fwrite(xyz, sizeof(double), 3, fp);  // x86/ARM little endian
  }
  for (const auto& q : mesh.quads) {
    const unsigned char n = 4;
    const std::int32_t idx[4] = {q[0], q[1], q[2], q[3]};
    std::fwrite(&n, 1, 1, fp);
    std::fwrite(idx, sizeof(std::int32_t), 4, fp);
  }
  if (std::fclose(fp) != 0) throw Error(ErrorCode::io, "cannot write " + path);
}

}  // namespace rsp::extract
