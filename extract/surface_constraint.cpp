#include "extract/surface_constraint.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "core/error.h"
#include "core/halfedge.h"
#include "extract/aabb_types.h"

namespace rsp::extract {

using namespace aabb;  // K, Point, Triangle, Segment, TriTree, SegTree, to_point (aabb_types.h)
using Vec3 = Eigen::Vector3d;

namespace {

Vec3 to_vec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return a + t * d;
}

}  // namespace

struct SurfaceConstraint::Trees {
  std::vector<Triangle> tris;
  std::vector<Segment> segments;
  std::unique_ptr<TriTree> tri_tree;
  std::unique_ptr<SegTree> seg_tree;
};

SurfaceConstraint::~SurfaceConstraint() = default;

SurfaceConstraint::SurfaceConstraint(const QuadMesh& qm, const core::Mesh& surface,
                                     const std::vector<char>& surface_edge_feature,
                                     const std::vector<int>& fixed_surface_vertices, bool fix_irregular_interior)
    : trees_(std::make_unique<Trees>()) {
  const core::HalfedgeMesh topo(surface.triangles, surface.num_vertices());
  const int ne = topo.num_edges(), nsv = topo.num_vertices(), nqv = qm.num_vertices();
  if (!surface_edge_feature.empty() && static_cast<int>(surface_edge_feature.size()) != ne)
    throw core::Error(core::ErrorCode::bad_input_data,
                      "smooth: surface_edge_feature has " + std::to_string(surface_edge_feature.size()) +
                          " entries, the surface has " + std::to_string(ne) + " edges");
  if (!qm.vertex_source.empty() && static_cast<int>(qm.vertex_source.size()) != nqv)
    throw core::Error(core::ErrorCode::bad_input_data, "smooth: vertex_source does not match the quad vertices");
  for (int v : fixed_surface_vertices)
    if (v < 0 || v >= nsv)
      throw core::Error(core::ErrorCode::bad_input_data, "smooth: fixed surface vertex " + std::to_string(v) +
                                                             " out of range");

  // Input feature curves: chains of feature/boundary edges split at corners (degree != 2 or listed).
  std::vector<char> feature(ne, 0);
  std::vector<int> fdeg(nsv, 0);
  for (int e = 0; e < ne; ++e) {
    feature[e] = topo.is_boundary_edge(e) || (!surface_edge_feature.empty() && surface_edge_feature[e] != 0);
    if (!feature[e]) continue;
    const int h = topo.edge_h0(e);
    ++fdeg[topo.from(h)];
    ++fdeg[topo.to(h)];
  }
  std::vector<char> corner(nsv, 0);
  for (int v = 0; v < nsv; ++v) corner[v] = fdeg[v] > 0 && fdeg[v] != 2;
  for (int v : fixed_surface_vertices) corner[v] = 1;
  std::vector<int> parent(ne);
  for (int e = 0; e < ne; ++e) parent[e] = e;
  std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  {
    std::vector<int> first_edge(nsv, -1);
    for (int e = 0; e < ne; ++e) {
      if (!feature[e]) continue;
      const int h = topo.edge_h0(e);
      for (int v : {topo.from(h), topo.to(h)}) {
        if (corner[v]) continue;
        if (first_edge[v] < 0)
          first_edge[v] = e;
        else
          parent[find(e)] = find(first_edge[v]);
      }
    }
  }
  std::vector<int> segment_curve;
  std::map<int, int> curve_id;
  for (int e = 0; e < ne; ++e) {
    if (!feature[e]) continue;
    const int root = find(e);
    auto it = curve_id.find(root);
    if (it == curve_id.end()) {
      it = curve_id.emplace(root, static_cast<int>(curve_segments_.size())).first;
      curve_segments_.emplace_back();
    }
    const int h = topo.edge_h0(e);
    curve_segments_[it->second].push_back(static_cast<int>(trees_->segments.size()));
    segment_curve.push_back(it->second);
    trees_->segments.emplace_back(to_point(surface.vertices.row(topo.from(h)).transpose()),
                                  to_point(surface.vertices.row(topo.to(h)).transpose()));
  }
  num_curves_ = static_cast<int>(curve_segments_.size());

  // Quad connectivity.
  const QuadMeshCheck check = check_quad_mesh(qm);
  std::vector<std::set<int>> nbr(nqv);
  vertex_quads_.assign(nqv, {});
  for (int qi = 0; qi < qm.num_quads(); ++qi) {
    const auto& q = qm.quads[qi];
    for (int i = 0; i < 4; ++i) {
      nbr[q[i]].insert(q[(i + 1) % 4]);
      nbr[q[i]].insert(q[(i + 3) % 4]);
      vertex_quads_[q[i]].push_back(qi);
    }
  }
  nbr_.assign(nqv, {});
  for (int v = 0; v < nqv; ++v) nbr_[v].assign(nbr[v].begin(), nbr[v].end());
  curve_nbr_.assign(nqv, {});
  for (const auto& e : qm.feature_edges) {
    curve_nbr_[e[0]].push_back(e[1]);
    curve_nbr_[e[1]].push_back(e[0]);
  }

  // Classification.
  const Eigen::Vector3d lo = surface.vertices.colwise().minCoeff(), hi = surface.vertices.colwise().maxCoeff();
  const double diag = std::max((hi - lo).norm(), 1e-300);
  kind_.assign(nqv, fixed);
  vertex_curve_.assign(nqv, -1);
  if (!trees_->segments.empty()) {
    trees_->seg_tree = std::make_unique<SegTree>(trees_->segments.begin(), trees_->segments.end());
    trees_->seg_tree->accelerate_distance_queries();
  }
  for (int v = 0; v < nqv; ++v) {
    if (vertex_quads_[v].empty()) continue;
    const int src = qm.vertex_source.empty() ? -1 : qm.vertex_source[v];
    const int cd = static_cast<int>(curve_nbr_[v].size());
    bool is_fixed = (src >= 0 && src < nsv && corner[src]) || cd == 1 || cd >= 3;
    if (cd == 0) is_fixed = is_fixed || check.on_boundary[v] || (fix_irregular_interior && check.valence[v] != 4);
    if (cd == 2) is_fixed = is_fixed || check.valence[v] != (check.on_boundary[v] ? 3 : 4);  // corners of the curve net
    bool on_curve = cd == 2;
    if (!is_fixed && cd == 2) {
      const Point p = to_point(qm.vertices.row(v).transpose());
      if (!trees_->seg_tree) {
        is_fixed = true;
      } else {
        const auto cp = trees_->seg_tree->closest_point_and_primitive(p);
        const double d = std::sqrt(CGAL::squared_distance(p, cp.first));
        if (d > 1e-6 * diag) {
          // A feature-tagged grid line continued past the end of an input curve (e.g. one trimmed at
          // a cusp): no input curve holds the vertex, so it is a surface vertex.
          on_curve = false;
        } else {
          vertex_curve_[v] = segment_curve[static_cast<int>(cp.second - trees_->segments.cbegin())];
        }
      }
    }
    kind_[v] = is_fixed ? fixed : (on_curve ? curve : free);
  }

  for (int f = 0; f < surface.num_faces(); ++f)
    trees_->tris.emplace_back(to_point(surface.vertices.row(surface.triangles(f, 0)).transpose()),
                              to_point(surface.vertices.row(surface.triangles(f, 1)).transpose()),
                              to_point(surface.vertices.row(surface.triangles(f, 2)).transpose()));
  if (!trees_->tris.empty()) {
    trees_->tri_tree = std::make_unique<TriTree>(trees_->tris.begin(), trees_->tris.end());
    trees_->tri_tree->accelerate_distance_queries();
  }
}

bool SurfaceConstraint::has_surface() const { return trees_->tri_tree != nullptr; }

int SurfaceConstraint::count(Kind k) const {
  int n = 0;
  for (size_t v = 0; v < kind_.size(); ++v) n += !vertex_quads_[v].empty() && kind_[v] == k;
  return n;
}

Vec3 SurfaceConstraint::closest_on_surface(const Vec3& x) const {
  return trees_->tri_tree ? to_vec(trees_->tri_tree->closest_point(to_point(x))) : x;
}

Vec3 SurfaceConstraint::surface_normal(const Vec3& x) const {
  if (!trees_->tri_tree) return Vec3::Zero();
  const auto cp = trees_->tri_tree->closest_point_and_primitive(to_point(x));
  const Triangle& t = *cp.second;
  const Vec3 a = to_vec(t[0]), b = to_vec(t[1]), c = to_vec(t[2]);
  const Vec3 n = (b - a).cross(c - a);
  return n.norm() > 0 ? Vec3(n.normalized()) : n;
}

double SurfaceConstraint::surface_distance(const Vec3& x) const {
  return trees_->tri_tree ? std::sqrt(trees_->tri_tree->squared_distance(to_point(x))) : 0.0;
}

Vec3 SurfaceConstraint::project(int v, const Vec3& x) const {
  if (kind_[v] != curve) return closest_on_surface(x);
  Vec3 best = x;
  double bd = std::numeric_limits<double>::infinity();
  for (int s : curve_segments_[vertex_curve_[v]]) {
    const Segment& seg = trees_->segments[s];
    const Vec3 y = closest_on_segment(x, to_vec(seg.source()), to_vec(seg.target()));
    const double d = (y - x).squaredNorm();
    if (d < bd) bd = d, best = y;
  }
  return best;
}

double SurfaceConstraint::curve_distance(int v, const Vec3& x) const {
  return kind_[v] == curve ? (project(v, x) - x).norm() : 0.0;
}

}  // namespace rsp::extract
