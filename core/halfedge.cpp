#include "core/halfedge.h"

#include <algorithm>
#include <string>
#include <utility>

#include "core/error.h"

namespace rsp::core {
namespace {

[[noreturn]] void fail(const std::string& msg) { throw Error(ErrorCode::bad_input_data, msg); }

// Union-find over faces for connected components.
int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

HalfedgeMesh::HalfedgeMesh(const MatX3i& triangles, int num_vertices)
    : num_vertices_(num_vertices), num_faces_(static_cast<int>(triangles.rows())), triangles_(triangles) {
  const int nh = 3 * num_faces_;
  tail_.resize(nh);
  for (int f = 0; f < num_faces_; ++f) {
    for (int c = 0; c < 3; ++c) {
      const int v = triangles(f, c);
      if (v < 0 || v >= num_vertices_)
        fail("face " + std::to_string(f) + " references vertex " + std::to_string(v) +
             " outside [0, " + std::to_string(num_vertices_) + ")");
      tail_[3 * f + c] = v;
    }
    if (tail_[3 * f] == tail_[3 * f + 1] || tail_[3 * f + 1] == tail_[3 * f + 2] ||
        tail_[3 * f] == tail_[3 * f + 2])
      fail("face " + std::to_string(f) + " repeats a vertex");
  }

  // Match halfedges by sorting (min vertex, max vertex, halfedge id): deterministic and O(H log H).
  std::vector<std::pair<std::pair<int, int>, int>> keys(nh);
  for (int h = 0; h < nh; ++h) {
    const int a = from(h), b = to(h);
    keys[h] = {{std::min(a, b), std::max(a, b)}, h};
  }
  std::sort(keys.begin(), keys.end());
  twin_.assign(nh, -1);
  edge_of_.assign(nh, -1);
  for (int s = 0; s < nh;) {
    int t = s + 1;
    while (t < nh && keys[t].first == keys[s].first) ++t;
    const int count = t - s;
    const int a = keys[s].first.first, b = keys[s].first.second;
    if (count > 2)
      fail("non-manifold edge (" + std::to_string(a) + ", " + std::to_string(b) + ") shared by " +
           std::to_string(count) + " faces");
    if (count == 2) {
      const int h = keys[s].second, g = keys[s + 1].second;
      if (from(h) == from(g))
        fail("inconsistent orientation: faces " + std::to_string(face(h)) + " and " +
             std::to_string(face(g)) + " traverse edge (" + std::to_string(a) + ", " +
             std::to_string(b) + ") in the same direction");
      twin_[h] = g;
      twin_[g] = h;
    }
    s = t;
  }
  // Edges in order of their lowest halfedge id; h0 is the interior halfedge (the lower id if both).
  for (int h = 0; h < nh; ++h) {
    if (edge_of_[h] >= 0) continue;
    const int e = static_cast<int>(edge_h0_.size());
    edge_h0_.push_back(h);
    edge_of_[h] = e;
    if (twin_[h] >= 0) edge_of_[twin_[h]] = e;
  }

  // Vertex rings: start at an outgoing boundary halfedge if any, walk ccw via twin(prev(h)).
  std::vector<int> start(num_vertices_, -1);
  std::vector<int> count(num_vertices_, 0);
  vertex_on_boundary_.assign(num_vertices_, 0);
  for (int h = 0; h < nh; ++h) {
    const int v = from(h);
    ++count[v];
    if (start[v] < 0) start[v] = h;
    if (twin_[h] < 0) {
      if (vertex_on_boundary_[v] && start[v] != h)
        fail("non-manifold vertex " + std::to_string(v) + ": more than one boundary fan meets there");
      vertex_on_boundary_[v] = 1;
      start[v] = h;
    }
  }
  ring_offset_.assign(num_vertices_ + 1, 0);
  for (int v = 0; v < num_vertices_; ++v) ring_offset_[v + 1] = ring_offset_[v] + count[v];
  ring_corners_.resize(nh);
  for (int v = 0; v < num_vertices_; ++v) {
    if (start[v] < 0) continue;
    int n = 0;
    int h = start[v];
    while (true) {
      ring_corners_[ring_offset_[v] + n++] = h;
      const int t = twin_[prev(h)];  // incoming halfedge's twin: outgoing in the next ccw face
      if (t < 0 || t == start[v] || n >= count[v]) break;
      h = t;
    }
    if (n != count[v])
      fail("non-manifold vertex " + std::to_string(v) + ": its faces form more than one fan (" +
           std::to_string(n) + " of " + std::to_string(count[v]) + " faces in the first fan)");
  }

  // Boundary loops: follow boundary halfedges tip to tail.
  std::vector<char> seen(nh, 0);
  for (int h = 0; h < nh; ++h) {
    if (twin_[h] >= 0 || seen[h]) continue;
    std::vector<int> loop;
    int g = h;
    while (!seen[g]) {
      seen[g] = 1;
      loop.push_back(g);
      // next boundary halfedge starts at to(g): it is the first corner of to(g)'s ring.
      g = ring_corners_[ring_offset_[to(g)]];
      RSP_ASSERT(twin_[g] < 0, "boundary walk left the boundary");
    }
    boundary_loops_.push_back(std::move(loop));
  }

  std::vector<int> parent(num_faces_);
  for (int f = 0; f < num_faces_; ++f) parent[f] = f;
  for (int h = 0; h < nh; ++h)
    if (twin_[h] >= 0) {
      const int a = find_root(parent, face(h)), b = find_root(parent, face(twin_[h]));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  face_component_.assign(num_faces_, -1);
  std::vector<int> id_of_root(num_faces_, -1);
  for (int f = 0; f < num_faces_; ++f) {
    const int r = find_root(parent, f);
    if (id_of_root[r] < 0) id_of_root[r] = num_components_++;
    face_component_[f] = id_of_root[r];
  }
}

int HalfedgeMesh::euler_characteristic() const {
  int used = 0;
  for (int v = 0; v < num_vertices_; ++v) used += is_isolated_vertex(v) ? 0 : 1;
  return used - num_edges() + num_faces_;
}

int HalfedgeMesh::genus() const {
  return (2 * num_components_ - euler_characteristic() - num_boundary_loops()) / 2;
}

}  // namespace rsp::core
