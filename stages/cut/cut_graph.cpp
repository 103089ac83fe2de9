#include "stages/cut/cut_graph.h"

#include <algorithm>
#include <cstdio>
#include <deque>
#include <numeric>
#include <sstream>

#include "core/error.h"

namespace rsp::stages {
namespace {

using core::Error;
using core::ErrorCode;
using core::HalfedgeMesh;

int mod4(int k) { return ((k % 4) + 4) % 4; }

// Interior cones and boundary cones as a per-vertex flag.
std::vector<char> cone_flags(const HalfedgeMesh& topo, const FrameField& field) {
  std::vector<char> cone(topo.num_vertices(), 0);
  for (int v : field.cones) cone.at(v) = 1;
  for (int v : field.boundary_cones) cone.at(v) = 1;
  return cone;
}

struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(int n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(int a, int b) { p[find(a)] = find(b); }
};

}  // namespace

CutGraph build_cut_graph(const HalfedgeMesh& topo, const FrameField& field, const CutOptions& options) {
  const int nf = topo.num_faces(), ne = topo.num_edges(), nv = topo.num_vertices();
  if (static_cast<int>(field.edge_jump.size()) != ne)
    throw Error(ErrorCode::bad_input_data, "build_cut_graph: frame field has " +
                                               std::to_string(field.edge_jump.size()) + " edge jumps, mesh has " +
                                               std::to_string(ne) + " edges");
  if (topo.num_components() > 1)
    throw Error(ErrorCode::bad_input_data, "build_cut_graph: mesh has " + std::to_string(topo.num_components()) +
                                               " components; cut one component at a time");
  if (nf == 0) throw Error(ErrorCode::bad_input_data, "build_cut_graph: empty mesh");
  if (options.seed_face < 0 || options.seed_face >= nf)
    throw Error(ErrorCode::bad_config, "build_cut_graph: seed_face " + std::to_string(options.seed_face) +
                                           " out of range [0, " + std::to_string(nf) + ")");
  CutGraph cut;
  // 1. Dual BFS tree avoiding jump and boundary edges.
  std::vector<char> seen(nf, 0), crossed(ne, 0);
  std::deque<int> queue{options.seed_face};
  seen[options.seed_face] = 1;
  int reached = 1;
  while (!queue.empty()) {
    const int f = queue.front();
    queue.pop_front();
    for (int c = 0; c < 3; ++c) {
      const int h = HalfedgeMesh::halfedge(f, c), t = topo.twin(h);
      if (t < 0) continue;
      const int e = topo.edge(h), g = HalfedgeMesh::face(t);
      if (field.edge_jump[e] != 0 || seen[g]) continue;
      seen[g] = 1;
      crossed[e] = 1;
      ++reached;
      queue.push_back(g);
    }
  }
  if (reached != nf) {
    std::ostringstream os;
    os << "build_cut_graph: jump edges disconnect the dual graph (" << reached << " of " << nf
       << " faces reached from face " << options.seed_face
       << "); the frame field must be BFS-labelled (RSP_MATH 3.4)";
    throw Error(ErrorCode::bad_input_data, os.str());
  }
  // 2. Complement of the tree among interior edges.
  cut.edge_cut.assign(ne, 0);
  cut.vertex_cut_degree.assign(nv, 0);
  for (int e = 0; e < ne; ++e) {
    if (topo.is_boundary_edge(e) || crossed[e]) continue;
    cut.edge_cut[e] = 1;
    const int h = topo.edge_h0(e);
    ++cut.vertex_cut_degree[topo.from(h)];
    ++cut.vertex_cut_degree[topo.to(h)];
  }
  // Incident edges per vertex (CSR).
  std::vector<int> off(nv + 1, 0), inc(2 * ne);
  for (int e = 0; e < ne; ++e) {
    const int h = topo.edge_h0(e);
    ++off[topo.from(h) + 1];
    ++off[topo.to(h) + 1];
  }
  for (int v = 0; v < nv; ++v) off[v + 1] += off[v];
  {
    std::vector<int> pos(off.begin(), off.end() - 1);
    for (int e = 0; e < ne; ++e) {
      const int h = topo.edge_h0(e);
      inc[pos[topo.from(h)]++] = e;
      inc[pos[topo.to(h)]++] = e;
    }
  }
  auto other_end = [&](int e, int v) {
    const int h = topo.edge_h0(e);
    return topo.from(h) == v ? topo.to(h) : topo.from(h);
  };
  // 3. Pruning of dangling branches at regular interior vertices.
  const std::vector<char> cone = cone_flags(topo, field);
  auto prunable = [&](int v) {
    return cut.vertex_cut_degree[v] == 1 && !cone[v] && !topo.is_boundary_vertex(v);
  };
  if (options.prune) {
    std::deque<int> leaves;
    for (int v = 0; v < nv; ++v)
      if (prunable(v)) leaves.push_back(v);
    while (!leaves.empty()) {
      const int v = leaves.front();
      leaves.pop_front();
      if (!prunable(v)) continue;
      int e = -1;
      for (int k = off[v]; k < off[v + 1]; ++k)
        if (cut.edge_cut[inc[k]]) e = inc[k];
      RSP_ASSERT(e >= 0, "leaf vertex " << v << " has no cut edge");
      if (field.edge_jump[e] != 0) {
        // Impossible for a consistent field (ring holonomy at a regular vertex is 0 mod 4): keep the
        // edge so that check_cut_graph reports the dangling leaf at this vertex.
        continue;
      }
      cut.edge_cut[e] = 0;
      --cut.vertex_cut_degree[v];
      const int w = other_end(e, v);
      --cut.vertex_cut_degree[w];
      ++cut.num_pruned_edges;
      if (prunable(w)) leaves.push_back(w);
    }
  }
  cut.num_cut_edges = static_cast<int>(std::count(cut.edge_cut.begin(), cut.edge_cut.end(), 1));
  // Transition jumps per halfedge.
  cut.halfedge_jump.assign(3 * nf, 0);
  for (int e = 0; e < ne; ++e) {
    if (topo.is_boundary_edge(e)) continue;
    const int k = field.edge_jump[e];
    if (!cut.edge_cut[e]) {
      RSP_ASSERT(k == 0, "non-cut edge " << e << " carries jump " << k);
      continue;
    }
    cut.halfedge_jump[topo.edge_h0(e)] = mod4(k);
    cut.halfedge_jump[topo.edge_h1(e)] = mod4(-k);
  }
  // 4. Nodes and arcs.
  cut.vertex_is_node.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    const int d = cut.vertex_cut_degree[v];
    if (d > 0 && (d != 2 || cone[v] || topo.is_boundary_vertex(v))) cut.vertex_is_node[v] = 1;
  }
  cut.edge_arc.assign(ne, -1);
  auto trace_arc = [&](int start, int first_edge) {
    CutArc arc;
    arc.vertices.push_back(start);
    int v = start, e = first_edge;
    const int id = static_cast<int>(cut.arcs.size());
    while (true) {
      cut.edge_arc[e] = id;
      const int h0 = topo.edge_h0(e);
      const int h = topo.from(h0) == v ? h0 : topo.edge_h1(e);
      const int jump = cut.halfedge_jump[h];
      if (arc.halfedges.empty()) {
        arc.jump = jump;
      } else if (jump != arc.jump) {
        std::ostringstream os;
        os << "cut arc " << id << " changes rotation from " << arc.jump << " to " << jump << " at vertex " << v
           << " (inconsistent frame holonomy at a regular vertex)";
        throw Error(ErrorCode::internal, os.str());
      }
      arc.halfedges.push_back(h);
      v = topo.to(h);
      arc.vertices.push_back(v);
      if (cut.vertex_is_node[v]) break;
      int next = -1;
      for (int k = off[v]; k < off[v + 1]; ++k)
        if (cut.edge_cut[inc[k]] && inc[k] != e) next = inc[k];
      RSP_ASSERT(next >= 0, "degree-2 vertex " << v << " has one cut edge");
      e = next;
      if (cut.edge_arc[e] >= 0) break;  // closed loop back to start
    }
    cut.arcs.push_back(std::move(arc));
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (int v = 0; v < nv; ++v) {
      if (pass == 1 && cut.vertex_cut_degree[v] > 0 && !cut.vertex_is_node[v]) {
        // Pure cycle without any node: make its smallest vertex a node.
        bool untraced = false;
        for (int k = off[v]; k < off[v + 1]; ++k)
          if (cut.edge_cut[inc[k]] && cut.edge_arc[inc[k]] < 0) untraced = true;
        if (untraced) cut.vertex_is_node[v] = 1;
      }
      if (!cut.vertex_is_node[v]) continue;
      for (int k = off[v]; k < off[v + 1]; ++k) {
        const int e = inc[k];
        if (cut.edge_cut[e] && cut.edge_arc[e] < 0) trace_arc(v, e);
      }
    }
  }
  // 5. Vertex copies per corner (RSP_MATH 6.2 step 4).
  cut.corner_copy.assign(3 * nf, -1);
  for (int v = 0; v < nv; ++v) {
    std::vector<int> ring = topo.vertex_corners(v);
    if (ring.empty()) continue;
    const int n = static_cast<int>(ring.size());
    std::vector<char> crossing(n);
    for (int i = 0; i < n; ++i) {
      const int hin = HalfedgeMesh::prev(ring[i]);
      crossing[i] = topo.twin(hin) >= 0 && cut.edge_cut[topo.edge(hin)];
    }
    if (!topo.is_boundary_vertex(v)) {
      const auto it = std::find(crossing.begin(), crossing.end(), 1);
      if (it != crossing.end()) {
        const int r = static_cast<int>(it - crossing.begin()) + 1;  // start right after a cut edge
        std::rotate(ring.begin(), ring.begin() + (r % n), ring.end());
        std::rotate(crossing.begin(), crossing.begin() + (r % n), crossing.end());
      }
    }
    int cur = cut.num_copies();
    cut.copy_vertex.push_back(v);
    for (int i = 0; i < n; ++i) {
      cut.corner_copy[ring[i]] = cur;
      if (crossing[i] && i < n - 1) {
        cur = cut.num_copies();
        cut.copy_vertex.push_back(v);
      }
    }
  }
  return cut;
}

std::string CutCheck::summary() const {
  std::ostringstream os;
  os << "chi=" << euler_characteristic << " boundary_loops=" << boundary_loops << " cones_off_cut=" << cones_off_cut
     << " dangling_leaves=" << dangling_leaves << " cut_edges_not_split=" << cut_edges_not_split
     << " non_manifold_copies=" << non_manifold_copies << " jump_edges_not_cut=" << jump_edges_not_cut
     << " cycle_rank=" << cycle_rank;
  if (!offending_vertices.empty()) {
    os << " offending vertices:";
    for (int v : offending_vertices) os << ' ' << v;
  }
  return os.str();
}

CutCheck check_cut_graph(const HalfedgeMesh& topo, const FrameField& field, const CutGraph& cut) {
  const int nf = topo.num_faces(), ne = topo.num_edges(), nv = topo.num_vertices();
  CutCheck chk;
  auto offend = [&](int v) {
    if (chk.offending_vertices.size() < 10) chk.offending_vertices.push_back(v);
  };
  int interior_uncut = 0, ncut = 0, nbnd = 0;
  for (int e = 0; e < ne; ++e) {
    if (topo.is_boundary_edge(e))
      ++nbnd;
    else if (cut.edge_cut[e])
      ++ncut;
    else
      ++interior_uncut;
    if (!topo.is_boundary_edge(e) && field.edge_jump[e] != 0 && !cut.edge_cut[e]) ++chk.jump_edges_not_cut;
  }
  chk.cut_mesh_vertices = cut.num_copies();
  chk.cut_mesh_edges = interior_uncut + 2 * ncut + nbnd;
  chk.cut_mesh_faces = nf;
  chk.euler_characteristic = chk.cut_mesh_vertices - chk.cut_mesh_edges + chk.cut_mesh_faces;
  // Boundary of the cut mesh: boundary halfedges plus both halfedges of every cut edge.
  std::vector<int> out(cut.num_copies(), -1);
  std::vector<int> bnd;
  for (int h = 0; h < 3 * nf; ++h) {
    const int t = topo.twin(h);
    if (t >= 0 && !cut.edge_cut[topo.edge(h)]) continue;
    bnd.push_back(h);
    const int a = cut.corner_copy[h];
    if (out[a] >= 0) {
      ++chk.non_manifold_copies;
      offend(cut.copy_vertex[a]);
    }
    out[a] = h;
  }
  std::vector<char> visited(3 * nf, 0);
  for (int h : bnd) {
    if (visited[h]) continue;
    ++chk.boundary_loops;
    int g = h;
    while (g >= 0 && !visited[g]) {
      visited[g] = 1;
      g = out[cut.corner_copy[HalfedgeMesh::next(g)]];
    }
  }
  for (int e = 0; e < ne; ++e) {
    if (!cut.edge_cut[e]) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const int i0 = cut.corner_copy[h0], j0 = cut.corner_copy[HalfedgeMesh::next(h0)];
    const int j1 = cut.corner_copy[h1], i1 = cut.corner_copy[HalfedgeMesh::next(h1)];
    if (i0 == i1 && j0 == j1) {
      ++chk.cut_edges_not_split;
      offend(topo.from(h0));
    }
  }
  std::vector<char> cone(nv, 0);
  for (int v : field.cones) cone[v] = 1;
  for (int v : field.boundary_cones) cone[v] = 1;
  for (int v : field.cones)
    if (cut.vertex_cut_degree[v] == 0) {
      ++chk.cones_off_cut;
      offend(v);
    }
  for (int v = 0; v < nv; ++v)
    if (cut.vertex_cut_degree[v] == 1 && !cone[v] && !topo.is_boundary_vertex(v)) {
      ++chk.dangling_leaves;
      offend(v);
    }
  // Cycle rank of the cut graph.
  UnionFind uf(nv);
  int vcut = 0, comps = 0;
  for (int e = 0; e < ne; ++e)
    if (cut.edge_cut[e]) uf.unite(topo.from(topo.edge_h0(e)), topo.to(topo.edge_h0(e)));
  for (int v = 0; v < nv; ++v)
    if (cut.vertex_cut_degree[v] > 0) {
      ++vcut;
      if (uf.find(v) == v) ++comps;
    }
  chk.cycle_rank = ncut - vcut + comps;
  return chk;
}

void write_cut_obj(const std::string& path, const core::Mesh& mesh, const CutGraph& cut) {
  FILE* fp = std::fopen(path.c_str(), "w");
  if (!fp) throw Error(ErrorCode::io, "write_cut_obj: cannot open '" + path + "' for writing");
  std::fprintf(fp, "# rsp-remesh cut graph: %d cut edges, %zu arcs, %d vertex copies\n", cut.num_cut_edges,
               cut.arcs.size(), cut.num_copies());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    std::fprintf(fp, "v %.17g %.17g %.17g\n", mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
  for (int f = 0; f < mesh.num_faces(); ++f)
    std::fprintf(fp, "f %d %d %d\n", mesh.triangles(f, 0) + 1, mesh.triangles(f, 1) + 1, mesh.triangles(f, 2) + 1);
  for (size_t a = 0; a < cut.arcs.size(); ++a) {
    std::fprintf(fp, "# arc %zu jump %d\nl", a, cut.arcs[a].jump);
    for (int v : cut.arcs[a].vertices) std::fprintf(fp, " %d", v + 1);
    std::fprintf(fp, "\n");
  }
  const bool ok = std::ferror(fp) == 0;
  if (std::fclose(fp) != 0 || !ok) throw Error(ErrorCode::io, "write_cut_obj: error writing '" + path + "'");
}

}  // namespace rsp::stages
