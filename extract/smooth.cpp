#include "extract/smooth.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <memory>
#include <map>
#include <set>

#include "core/error.h"
#include "extract/aabb_types.h"
#include "core/halfedge.h"

namespace rsp::extract {
namespace {

using namespace aabb;  // K, Point, Triangle, Segment, TriTree, SegTree, to_point (aabb_types.h)
using Vec3 = Eigen::Vector3d;

Vec3 to_vec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return a + t * d;
}

// Minimum over the 4 corners of (e1 x e2) . n / (|e1| |e2|) of quad q, with vertex v at x (if v >= 0).
double quad_min_jacobian(const QuadMesh& qm, const std::array<int, 4>& q, const Vec3& n, int v, const Vec3& x) {
  Vec3 P[4];
  for (int i = 0; i < 4; ++i) P[i] = q[i] == v ? x : Vec3(qm.vertices.row(q[i]).transpose());
  double sj = 1.0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = P[(i + 1) % 4] - P[i], b = P[(i + 3) % 4] - P[i];
    const double la = a.norm(), lb = b.norm();
    sj = std::min(sj, la > 0 && lb > 0 ? a.cross(b).dot(n) / (la * lb) : -1.0);
  }
  return sj;
}

// Max over the 4 corners of |corner angle - 90 deg| (3D angle between the two corner edges), with
// vertex v at x (if v >= 0); the per-quad quality of the metrics.
double quad_max_deviation(const QuadMesh& qm, const std::array<int, 4>& q, int v, const Vec3& x) {
  Vec3 P[4];
  for (int i = 0; i < 4; ++i) P[i] = q[i] == v ? x : Vec3(qm.vertices.row(q[i]).transpose());
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = P[(i + 1) % 4] - P[i], b = P[(i + 3) % 4] - P[i];
    const double la = a.norm(), lb = b.norm();
    const double angle = la > 0 && lb > 0 ? std::acos(std::clamp(a.dot(b) / (la * lb), -1.0, 1.0)) * 180.0 / M_PI : 0.0;
    worst = std::max(worst, std::abs(angle - 90.0));
  }
  return worst;
}

Vec3 newell_normal(const QuadMesh& qm, const std::array<int, 4>& q) {
  Vec3 n = Vec3::Zero();
  for (int i = 0; i < 4; ++i)
    n += Vec3(qm.vertices.row(q[i]).transpose()).cross(Vec3(qm.vertices.row(q[(i + 1) % 4]).transpose()));
  return n.norm() > 0 ? Vec3(n.normalized()) : n;
}

}  // namespace

SmoothReport smooth_quad_mesh(QuadMesh& qm, const core::Mesh& surface, const std::vector<char>& surface_edge_feature,
                              const std::vector<int>& fixed_surface_vertices, const SmoothOptions& options) {
  SmoothReport rep;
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
  const Eigen::MatrixX3d original = qm.vertices;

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
  std::vector<Segment> segments;
  std::vector<int> segment_curve;
  std::map<int, int> curve_id;
  std::vector<std::vector<int>> curve_segments;
  for (int e = 0; e < ne; ++e) {
    if (!feature[e]) continue;
    const int root = find(e);
    auto it = curve_id.find(root);
    if (it == curve_id.end()) {
      it = curve_id.emplace(root, static_cast<int>(curve_segments.size())).first;
      curve_segments.emplace_back();
    }
    const int h = topo.edge_h0(e);
    curve_segments[it->second].push_back(static_cast<int>(segments.size()));
    segment_curve.push_back(it->second);
    segments.emplace_back(to_point(surface.vertices.row(topo.from(h)).transpose()),
                          to_point(surface.vertices.row(topo.to(h)).transpose()));
  }
  rep.num_curves = static_cast<int>(curve_segments.size());

  // Quad connectivity.
  const QuadMeshCheck check = check_quad_mesh(qm);
  std::vector<std::set<int>> nbr(nqv);
  std::vector<std::vector<int>> vertex_quads(nqv);
  for (int qi = 0; qi < qm.num_quads(); ++qi) {
    const auto& q = qm.quads[qi];
    for (int i = 0; i < 4; ++i) {
      nbr[q[i]].insert(q[(i + 1) % 4]);
      nbr[q[i]].insert(q[(i + 3) % 4]);
      vertex_quads[q[i]].push_back(qi);
    }
  }
  std::vector<std::vector<int>> curve_nbr(nqv);
  for (const auto& e : qm.feature_edges) {
    curve_nbr[e[0]].push_back(e[1]);
    curve_nbr[e[1]].push_back(e[0]);
  }

  // Classification: 0 fixed, 1 curve, 2 free.
  const Eigen::Vector3d lo = surface.vertices.colwise().minCoeff(), hi = surface.vertices.colwise().maxCoeff();
  const double diag = std::max((hi - lo).norm(), 1e-300);
  std::vector<int> kind(nqv, 0), vertex_curve(nqv, -1);
  std::unique_ptr<SegTree> seg_tree;
  if (!segments.empty()) {
    seg_tree = std::make_unique<SegTree>(segments.begin(), segments.end());
    seg_tree->accelerate_distance_queries();
  }
  for (int v = 0; v < nqv; ++v) {
    if (vertex_quads[v].empty()) continue;
    const int src = qm.vertex_source.empty() ? -1 : qm.vertex_source[v];
    const int cd = static_cast<int>(curve_nbr[v].size());
    bool fixed = (src >= 0 && src < nsv && corner[src]) || cd == 1 || cd >= 3;
    if (cd == 0) fixed = fixed || check.on_boundary[v] || check.valence[v] != 4;
    if (cd == 2) fixed = fixed || check.valence[v] != (check.on_boundary[v] ? 3 : 4);  // corners of the curve net
    if (!fixed && cd == 2) {
      const Point p = to_point(qm.vertices.row(v).transpose());
      if (!seg_tree) {
        fixed = true;
      } else {
        const auto cp = seg_tree->closest_point_and_primitive(p);
        const double d = std::sqrt(CGAL::squared_distance(p, cp.first));
        if (d > 1e-6 * diag) {
          fixed = true;  // not on an input feature curve: leave it
        } else {
          vertex_curve[v] = segment_curve[static_cast<int>(cp.second - segments.begin())];
        }
      }
    }
    kind[v] = fixed ? 0 : (cd == 2 ? 1 : 2);
    rep.fixed_vertices += kind[v] == 0;
    rep.curve_vertices += kind[v] == 1;
    rep.free_vertices += kind[v] == 2;
  }

  std::vector<Triangle> tris;
  for (int f = 0; f < surface.num_faces(); ++f)
    tris.emplace_back(to_point(surface.vertices.row(surface.triangles(f, 0)).transpose()),
                      to_point(surface.vertices.row(surface.triangles(f, 1)).transpose()),
                      to_point(surface.vertices.row(surface.triangles(f, 2)).transpose()));
  TriTree tri_tree(tris.begin(), tris.end());
  tri_tree.accelerate_distance_queries();

  auto project_curve = [&](int c, const Vec3& x) {
    Vec3 best = x;
    double bd = std::numeric_limits<double>::infinity();
    for (int s : curve_segments[c]) {
      const Vec3 y = closest_on_segment(x, to_vec(segments[s].source()), to_vec(segments[s].target()));
      const double d = (y - x).squaredNorm();
      if (d < bd) bd = d, best = y;
    }
    return best;
  };

  for (int it = 0; it < options.iterations && !tris.empty(); ++it) {
    for (int v = 0; v < nqv; ++v) {
      if (kind[v] == 0) continue;
      const Vec3 x = qm.vertices.row(v).transpose();
      Vec3 avg = Vec3::Zero();
      if (kind[v] == 1) {
        for (int w : curve_nbr[v]) avg += qm.vertices.row(w).transpose();
        avg /= 2.0;
      } else {
        for (int w : nbr[v]) avg += qm.vertices.row(w).transpose();
        avg /= static_cast<double>(nbr[v].size());
      }
      // Backtracking on the step: the first of step, step/2, step/4 whose move passes the guards.
      bool ok = false;
      Vec3 y = x;
      for (int attempt = 0; attempt < 3 && !ok; ++attempt) {
        const double t = options.step / static_cast<double>(1 << attempt);
        y = x + t * (avg - x);
        y = kind[v] == 1 ? project_curve(vertex_curve[v], y) : to_vec(tri_tree.closest_point(to_point(y)));
        ok = true;
        double max_before = 0.0, max_after = 0.0, sum_before = 0.0, sum_after = 0.0;
        for (int qi : vertex_quads[v]) {
          const auto& q = qm.quads[qi];
          const Vec3 n = newell_normal(qm, q);
          if (quad_min_jacobian(qm, q, n, v, y) < std::min(quad_min_jacobian(qm, q, n, -1, x), options.min_scaled_jacobian)) {
            ok = false;
            break;
          }
          const double db = quad_max_deviation(qm, q, -1, x), da = quad_max_deviation(qm, q, v, y);
          max_before = std::max(max_before, db), max_after = std::max(max_after, da);
          sum_before += db, sum_after += da;
        }
        // The worst incident quad never gets worse and the incident quads get better on average.
        ok = ok && max_after <= max_before && sum_after < sum_before;
      }
      if (!ok) {
        ++rep.moves_rejected;
        continue;
      }
      ++rep.moves_accepted;
      qm.vertices.row(v) = y.transpose();
    }
  }

  for (int v = 0; v < nqv; ++v) {
    if (vertex_quads[v].empty()) continue;
    const Vec3 x = qm.vertices.row(v).transpose();
    rep.max_displacement = std::max(rep.max_displacement, (x - Vec3(original.row(v).transpose())).norm());
    if (!tris.empty()) rep.max_surface_distance = std::max(rep.max_surface_distance, std::sqrt(tri_tree.squared_distance(to_point(x))));
    if (kind[v] == 1) rep.max_curve_distance = std::max(rep.max_curve_distance, (project_curve(vertex_curve[v], x) - x).norm());
  }
  return rep;
}

}  // namespace rsp::extract
