#include "extract/smooth.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <memory>
#include <map>
#include <set>

#include "core/error.h"
#include "extract/surface_constraint.h"

namespace rsp::extract {
namespace {

using Vec3 = Eigen::Vector3d;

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
  const int nqv = qm.num_vertices();
  const Eigen::MatrixX3d original = qm.vertices;
  const SurfaceConstraint sc(qm, surface, surface_edge_feature, fixed_surface_vertices);
  rep.num_curves = sc.num_curves();
  rep.fixed_vertices = sc.count(SurfaceConstraint::fixed);
  rep.curve_vertices = sc.count(SurfaceConstraint::curve);
  rep.free_vertices = sc.count(SurfaceConstraint::free);

  for (int it = 0; it < options.iterations && sc.has_surface(); ++it) {
    for (int v = 0; v < nqv; ++v) {
      if (!sc.used(v) || sc.kind(v) == SurfaceConstraint::fixed) continue;
      const Vec3 x = qm.vertices.row(v).transpose();
      Vec3 avg = Vec3::Zero();
      if (sc.kind(v) == SurfaceConstraint::curve) {
        for (int w : sc.curve_neighbours(v)) avg += qm.vertices.row(w).transpose();
        avg /= 2.0;
      } else {
        for (int w : sc.neighbours(v)) avg += qm.vertices.row(w).transpose();
        avg /= static_cast<double>(sc.neighbours(v).size());
      }
      // Backtracking on the step: the first of step, step/2, step/4 whose move passes the guards.
      bool ok = false;
      Vec3 y = x;
      for (int attempt = 0; attempt < 3 && !ok; ++attempt) {
        const double t = options.step / static_cast<double>(1 << attempt);
        y = x + t * (avg - x);
        y = sc.project(v, y);
        ok = true;
        double max_before = 0.0, max_after = 0.0, sum_before = 0.0, sum_after = 0.0;
        for (int qi : sc.vertex_quads(v)) {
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
    if (!sc.used(v)) continue;
    const Vec3 x = qm.vertices.row(v).transpose();
    rep.max_displacement = std::max(rep.max_displacement, (x - Vec3(original.row(v).transpose())).norm());
    rep.max_surface_distance = std::max(rep.max_surface_distance, sc.surface_distance(x));
    rep.max_curve_distance = std::max(rep.max_curve_distance, sc.curve_distance(v, x));
  }
  return rep;
}

}  // namespace rsp::extract
