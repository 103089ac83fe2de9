#include "extract/untangle_quads.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "extract/quad_metrics.h"
#include "extract/surface_constraint.h"

namespace rsp::extract {
namespace {

using Vec3 = Eigen::Vector3d;

double quad_sj(const QuadMesh& qm, int qi, int v, const Vec3& x) {
  const auto& q = qm.quads[qi];
  Vec3 P[4];
  for (int i = 0; i < 4; ++i) P[i] = q[i] == v ? x : Vec3(qm.vertices.row(q[i]).transpose());
  return quad_scaled_jacobian(P[0], P[1], P[2], P[3]);
}

double local_min(const QuadMesh& qm, const SurfaceConstraint& sc, int v, const Vec3& x) {
  double m = 1.0;
  for (int qi : sc.vertex_quads(v)) m = std::min(m, quad_sj(qm, qi, v, x));
  return m;
}

}  // namespace

UntangleReport untangle_inverted_quads(QuadMesh& qm, const core::Mesh& surface,
                                       const std::vector<char>& surface_edge_feature,
                                       const std::vector<int>& fixed_surface_vertices, const UntangleOptions& options) {
  UntangleReport rep;
  const int nq = qm.num_quads();
  std::vector<int> inverted;
  for (int qi = 0; qi < nq; ++qi) {
    const double sj = quad_sj(qm, qi, -1, Vec3::Zero());
    rep.min_scaled_jacobian_before = std::min(rep.min_scaled_jacobian_before, sj);
    if (sj < 0) inverted.push_back(qi);
  }
  rep.inverted_before = static_cast<int>(inverted.size());
  rep.min_scaled_jacobian_after = rep.min_scaled_jacobian_before;
  rep.inverted_after = rep.inverted_before;
  if (inverted.empty()) return rep;

  const SurfaceConstraint sc(qm, surface, surface_edge_feature, fixed_surface_vertices);
  if (!sc.has_surface()) return rep;
  const Eigen::MatrixX3d original = qm.vertices;
  std::set<int> region;  // vertices that may move
  for (int qi : inverted)
    for (int v : qm.quads[qi]) region.insert(v);
  for (int ring = 0; ring <= options.rings; ++ring) {
    if (ring > 0) {
      std::set<int> grown = region;
      for (int v : region)
        for (int w : sc.neighbours(v)) grown.insert(w);
      region.swap(grown);
    }
    for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
      bool moved = false;
      for (int v : region) {
        if (sc.kind(v) == SurfaceConstraint::fixed) continue;
        const Vec3 x = qm.vertices.row(v).transpose();
        const double f0 = local_min(qm, sc, v, x);
        if (f0 >= options.target) continue;
        // Step lengths from the mean incident edge length; directions in the tangent plane.
        double len = 0.0;
        for (int w : sc.neighbours(v)) len += (Vec3(qm.vertices.row(w).transpose()) - x).norm();
        len /= std::max<size_t>(1, sc.neighbours(v).size());
        Vec3 n = sc.surface_normal(x);
        if (n.isZero()) continue;
        Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
        Vec3 best = x;
        double best_f = f0;
        for (double s : {0.4, 0.2, 0.1, 0.05})
          for (int k = 0; k < 16; ++k) {
            const double a = 2.0 * M_PI * k / 16.0;
            const Vec3 y = sc.project(v, x + s * len * (std::cos(a) * t1 + std::sin(a) * t2));
            const double f = local_min(qm, sc, v, y);
            if (f > best_f + 1e-12) best_f = f, best = y;
          }
        if (best_f > f0 + 1e-12) {
          qm.vertices.row(v) = best.transpose();
          moved = true;
        }
      }
      if (!moved) break;
    }
    // Done when no quad is inverted and the region's quads reach the target.
    bool done = true;
    for (int qi = 0; qi < nq && done; ++qi) done = quad_sj(qm, qi, -1, Vec3::Zero()) >= 0;
    for (int v : region)
      for (int qi : sc.vertex_quads(v)) done = done && quad_sj(qm, qi, -1, Vec3::Zero()) >= options.target;
    if (done) break;
  }
  rep.min_scaled_jacobian_after = 1.0;
  rep.inverted_after = 0;
  for (int qi = 0; qi < nq; ++qi) {
    const double sj = quad_sj(qm, qi, -1, Vec3::Zero());
    rep.min_scaled_jacobian_after = std::min(rep.min_scaled_jacobian_after, sj);
    rep.inverted_after += sj < 0;
  }
  for (int v = 0; v < qm.num_vertices(); ++v) {
    const double d = (qm.vertices.row(v) - original.row(v)).norm();
    rep.vertices_moved += d > 0;
    rep.max_displacement = std::max(rep.max_displacement, d);
  }
  return rep;
}

}  // namespace rsp::extract
