#include "stages/features/feature_curve_putback.h"

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rsp::stages::detail {
namespace {

using K = PutbackKernel;
using SM = PutbackMesh;
using VI = SM::Vertex_index;
using EI = SM::Edge_index;
using HI = SM::Halfedge_index;
using EdgeFlags = SM::Property_map<EI, bool>;
using VertexFlags = SM::Property_map<VI, bool>;
using Segments = std::vector<K::Segment_3>;
using SegmentTree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_segment_primitive<K, Segments::const_iterator>>>;

int constrained_valence(const SM& sm, const EdgeFlags& is_constrained, VI v) {
  int n = 0;
  if (sm.halfedge(v) == SM::null_halfedge()) return 0;  // isolated vertex
  for (HI h : CGAL::halfedges_around_target(sm.halfedge(v), sm)) n += is_constrained[sm.edge(h)];
  return n;
}

// A chain that closes on a vertex that is not a node (a loop without a node).
bool is_nodeless_loop(const SM& sm, const EdgeFlags& is_constrained, const VertexFlags& is_fixed, const std::vector<VI>& chain) {
  return chain.front() == chain.back() && !is_fixed[chain.front()] &&
         constrained_valence(sm, is_constrained, chain.front()) == 2;
}

// Chains of the constrained edges: vertex sequences between nodes (fixed vertices or constrained valence
// != 2); a loop without a node is closed (first == last).
std::vector<std::vector<VI>> constrained_chains(const SM& sm, const EdgeFlags& is_constrained, const VertexFlags& is_fixed) {
  auto is_node = [&](VI v) { return is_fixed[v] || constrained_valence(sm, is_constrained, v) != 2; };
  std::vector<char> visited(sm.num_edges(), 0);
  std::vector<std::vector<VI>> chains;
  // Walks from v along constrained edges starting with out-halfedge h until a node or a visited edge.
  auto walk = [&](VI start, HI h) {
    std::vector<VI> chain{start};
    for (;;) {
      visited[std::size_t(sm.edge(h))] = 1;
      const VI w = sm.target(h);
      chain.push_back(w);
      if (w == start || is_node(w)) break;
      HI next = SM::null_halfedge();
      for (HI g : CGAL::halfedges_around_source(w, sm))
        if (is_constrained[sm.edge(g)] && !visited[std::size_t(sm.edge(g))]) next = g;
      if (next == SM::null_halfedge()) break;
      h = next;
    }
    chains.push_back(std::move(chain));
  };
  for (VI v : sm.vertices()) {
    if (constrained_valence(sm, is_constrained, v) == 0 || !is_node(v)) continue;
    for (HI h : CGAL::halfedges_around_source(v, sm))
      if (is_constrained[sm.edge(h)] && !visited[std::size_t(sm.edge(h))]) walk(v, h);
  }
  for (EI e : sm.edges())
    if (is_constrained[e] && !visited[std::size_t(e)]) walk(sm.source(sm.halfedge(e)), sm.halfedge(e));
  return chains;
}

// Nearest point of the polyline pts to p (squared distance in d2).
K::Point_3 closest_on_polyline(const std::vector<K::Point_3>& pts, const K::Point_3& p, double* d2, int* index = nullptr) {
  K::Point_3 best = pts.front();
  double best_d2 = std::numeric_limits<double>::infinity();
  if (index) *index = 0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const K::Vector_3 ab = pts[i + 1] - pts[i], ap = p - pts[i];
    const double len2 = ab.squared_length();
    const double t = len2 > 0 ? std::clamp(CGAL::scalar_product(ap, ab) / len2, 0.0, 1.0) : 0.0;
    const K::Point_3 q = pts[i] + t * ab;
    const double d = CGAL::squared_distance(p, q);
    if (d < best_d2) {
      best_d2 = d;
      best = q;
      if (index) *index = int(i);
    }
  }
  if (pts.size() == 1) best_d2 = CGAL::squared_distance(p, best);
  *d2 = best_d2;
  return best;
}

// Normal (unnormalized) of face f with its vertex v placed at p.
K::Vector_3 face_normal_with(const SM& sm, SM::Face_index f, VI v, const K::Point_3& p) {
  std::vector<K::Point_3> c;
  for (VI w : CGAL::vertices_around_face(sm.halfedge(f), sm)) c.push_back(w == v ? p : sm.point(w));
  return CGAL::cross_product(c[1] - c[0], c[2] - c[0]);
}

}  // namespace

InputChains record_input_chains(const SM& sm, const std::vector<EI>& constrained, const EdgeFlags& is_constrained,
                                const VertexFlags& is_fixed, const SM::Property_map<VI, int>& input_id) {
  InputChains out;
  std::vector<int> edge_chain(sm.num_edges(), -1), edge_index(sm.num_edges(), -1);
  for (const auto& chain : constrained_chains(sm, is_constrained, is_fixed)) {
    std::vector<K::Point_3> pts;
    for (VI v : chain) pts.push_back(sm.point(v));
    for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
      const std::size_t e = std::size_t(sm.edge(sm.halfedge(chain[i], chain[i + 1])));
      edge_chain[e] = int(out.points.size());
      edge_index[e] = int(i);
    }
    const bool loop = is_nodeless_loop(sm, is_constrained, is_fixed, chain);
    std::vector<double> turn(pts.size(), 0.0);
    const int n = int(pts.size());
    for (int i = 0; i < n; ++i) {
      if (!loop && (i == 0 || i == n - 1)) continue;
      const K::Point_3& prev = pts[i > 0 ? i - 1 : n - 2];
      const K::Point_3& next = pts[i < n - 1 ? i + 1 : 1];
      const K::Vector_3 a = pts[i] - prev, b = next - pts[i];
      const double la = std::sqrt(a.squared_length()), lb = std::sqrt(b.squared_length());
      if (la > 0 && lb > 0)
        turn[i] = std::acos(std::clamp(CGAL::scalar_product(a, b) / (la * lb), -1.0, 1.0)) * 180.0 / M_PI;
    }
    out.turn_deg.push_back(std::move(turn));
    out.points.push_back(std::move(pts));
    if (loop)
      out.nodes.push_back({});  // a loop without a node
    else
      out.nodes.push_back({input_id[chain.front()], input_id[chain.back()]});
  }
  for (EI e : constrained) {
    out.segments.emplace_back(sm.point(sm.vertex(e, 0)), sm.point(sm.vertex(e, 1)));
    out.segment_chain.push_back(edge_chain[std::size_t(e)]);
    out.segment_index.push_back(edge_index[std::size_t(e)]);
  }
  return out;
}

PutbackCounts put_back_onto_input_chains(SM& sm, const EdgeFlags& is_constrained, const VertexFlags& is_fixed,
                                        const SM::Property_map<VI, int>& input_id, const InputChains& chains,
                                        double max_move, double max_turn_deg) {
  PutbackCounts counts;
  // The nearest segment of all chains (an AABB tree); a vertex whose nearest segment is not on its own
  // chain is projected onto its own chain instead.
  const auto& segments = chains.segments;
  const auto& segment_chain = chains.segment_chain;
  const auto& segment_index = chains.segment_index;
  if (segments.empty()) return counts;
  SegmentTree tree(segments.begin(), segments.end());
  tree.accelerate_distance_queries();

  // Each movable vertex's input chain: -1 not on a curve or fixed; -2 a node that is not fixed (any chain).
  std::vector<int> own(sm.num_vertices(), -1);
  for (const auto& chain : constrained_chains(sm, is_constrained, is_fixed)) {
    const bool loop = is_nodeless_loop(sm, is_constrained, is_fixed, chain);
    if (!loop) {
      for (VI end : {chain.front(), chain.back()})
        if (!is_fixed[end]) own[std::size_t(end)] = -2;
    }
    // Vertices to move: all but the end nodes (a loop without a node: all).
    const std::vector<VI> movable(chain.begin() + (loop ? 0 : 1), chain.end() - 1);
    if (movable.empty()) continue;
    // Candidates: the input chains between the same two nodes (or the loops); if there is none, all.
    std::vector<int> candidates;
    const int a = input_id[chain.front()], b = input_id[chain.back()];
    for (int c = 0; c < int(chains.points.size()); ++c) {
      const auto& n = chains.nodes[c];
      if (loop ? n.empty() : (n.size() == 2 && a >= 0 && b >= 0 && ((n[0] == a && n[1] == b) || (n[0] == b && n[1] == a))))
        candidates.push_back(c);
    }
    if (candidates.empty())
      for (int c = 0; c < int(chains.points.size()); ++c) candidates.push_back(c);
    int match = candidates.front();
    if (candidates.size() > 1) {  // the input chain nearest to the remeshed one (sum of squared distances)
      double best = std::numeric_limits<double>::infinity();
      for (int c : candidates) {
        double sum = 0, d2 = 0;
        for (VI v : movable) {
          closest_on_polyline(chains.points[c], sm.point(v), &d2);
          sum += d2;
          if (sum >= best) break;
        }
        if (sum < best) {
          best = sum;
          match = c;
        }
      }
    }
    for (VI v : movable) own[std::size_t(v)] = match;
  }

  for (VI v : sm.vertices()) {
    const int c = own[std::size_t(v)];
    if (c == -1) continue;
    const K::Point_3 p = sm.point(v);
    const auto hit = tree.closest_point_and_primitive(p);
    K::Point_3 q = hit.first;
    const std::size_t s = std::size_t(hit.second - segments.begin());
    int chain = segment_chain[s], index = segment_index[s];
    if (c >= 0 && chain != c) {
      double d2 = 0;
      q = closest_on_polyline(chains.points[c], p, &d2, &index);
      chain = c;
    }
    // Only onto a finely sampled piece of the input curve: the chain turns by at most max_turn_deg at the
    // segment's end points and their neighbours along the chain.
    if (chain >= 0 && max_turn_deg < 180.0) {
      const auto& turn = chains.turn_deg[std::size_t(chain)];
      const int n = int(turn.size());
      const bool closed = chains.nodes[std::size_t(chain)].empty();
      bool fine = true;
      for (int j = index - 1; j <= index + 2 && fine; ++j) {
        const int k = closed ? ((j % (n - 1)) + (n - 1)) % (n - 1) : j;
        if (k >= 0 && k < n) fine = turn[std::size_t(k)] <= max_turn_deg;
      }
      if (!fine) {
        ++counts.on_coarse_curves;
        continue;
      }
    }
    bool ok = CGAL::squared_distance(p, q) <= max_move * max_move;
    for (auto f : CGAL::faces_around_target(sm.halfedge(v), sm))
      if (ok && f != SM::null_face())
        ok = CGAL::scalar_product(face_normal_with(sm, f, v, p), face_normal_with(sm, f, v, q)) > 0;
    if (ok)
      sm.point(v) = q;
    else
      ++counts.off_curves;
  }
  return counts;
}

}  // namespace rsp::stages::detail
