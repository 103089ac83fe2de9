// Local multi-vertex relaxation of collapsed / inverted quads (see relax_collapsed.h).
#include "extract/relax_collapsed.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "core/log.h"
#include "extract/quad_metrics.h"
#include "extract/surface_constraint.h"

namespace rsp::extract {
namespace {

using Vec3 = Eigen::Vector3d;

// Smooth positive stand-in for the corner area D (Garanzha et al. 2021, eq. 4).
double chi(double d, double eps) { return 0.5 * (d + std::sqrt(d * d + eps * eps)); }


Vec3 pos(const QuadMesh& qm, int w) { return qm.vertices.row(w).transpose(); }

double quad_sj(const QuadMesh& qm, int qi) {
  const auto& q = qm.quads[qi];
  return quad_scaled_jacobian(pos(qm, q[0]), pos(qm, q[1]), pos(qm, q[2]), pos(qm, q[3]));
}

// Energy of one quad, vertex v at x, quad normal n (relax_collapsed.h). eps > 0: untangling, per
// corner the regularized MIPS term (|a|^2 + |b|^2) / (2 chi(D, eps len^2)). eps == 0: polishing a
// valid configuration, per corner 1 / sin(angle) (aspect-free: a squeezed rectangle is as good as
// a square, the angle metrics do not see aspect either) plus a small share of the MIPS term
// against edges shrinking to nothing; infinite unless every corner stays positive.
double quad_energy(const QuadMesh& qm, int qi, int v, const Vec3& x, const Vec3& n, double eps, double len2) {
  const auto& q = qm.quads[qi];
  Vec3 P[4];
  for (int i = 0; i < 4; ++i) P[i] = q[i] == v ? x : pos(qm, q[i]);
  constexpr double kMipsShare = 0.01;
  const double inf = std::numeric_limits<double>::infinity();
  double e = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = P[(i + 1) % 4] - P[i], b = P[(i + 3) % 4] - P[i];
    const double d = a.cross(b).dot(n), l2 = a.squaredNorm() + b.squaredNorm();
    if (eps > 0) {
      e += l2 / (2.0 * chi(d, eps * len2));
      continue;
    }
    if (!(d > 0)) return inf;
    e += std::sqrt(a.squaredNorm() * b.squaredNorm()) / d + kMipsShare * l2 / (2.0 * d);
  }
  return e;
}

// Largest deviation of a corner angle from 90 degrees (the metric of quad_metrics.h).
double max_corner_deviation(const QuadMesh& qm, int qi) {
  const auto& q = qm.quads[qi];
  double d = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = pos(qm, q[(i + 1) % 4]) - pos(qm, q[i]), b = pos(qm, q[(i + 3) % 4]) - pos(qm, q[i]);
    const double c = a.norm() > 0 && b.norm() > 0 ? a.dot(b) / (a.norm() * b.norm()) : 1.0;
    d = std::max(d, std::abs(std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI - 90.0));
  }
  return d;
}

struct MeshQuality {
  double min_sj = 1.0;
  int inverted = 0;
  double deviation_sum = 0.0;  // of the per-quad max corner deviation (degrees)
  bool valid() const { return inverted == 0 && min_sj > 0; }
  // Fewer inverted quads first; among valid results the smaller angle deviation, unless the worst
  // quad falls below min(the other's, threshold); else the larger minimum scaled Jacobian.
  bool better_than(const MeshQuality& o, double threshold) const {
    if (inverted != o.inverted) return inverted < o.inverted;
    if (valid() && o.valid() && min_sj >= std::min(o.min_sj, threshold))
      return deviation_sum < o.deviation_sum - 1e-9 || o.min_sj < std::min(min_sj, threshold);
    return min_sj > o.min_sj;
  }
};

MeshQuality quality(const QuadMesh& qm) {
  MeshQuality m;
  for (int qi = 0; qi < qm.num_quads(); ++qi) {
    const double sj = quad_sj(qm, qi);
    m.min_sj = std::min(m.min_sj, sj);
    m.inverted += sj < 0;
    m.deviation_sum += max_corner_deviation(qm, qi);
  }
  return m;
}

// The same over a subset of the quads (those a cluster's relaxation can change).
MeshQuality quality(const QuadMesh& qm, const std::vector<int>& quads) {
  MeshQuality m;
  for (int qi : quads) {
    const double sj = quad_sj(qm, qi);
    m.min_sj = std::min(m.min_sj, sj);
    m.inverted += sj < 0;
    m.deviation_sum += max_corner_deviation(qm, qi);
  }
  return m;
}

// Gauss-Seidel minimization of the region energy over the movable vertices: untangling with the
// regularized MIPS energy for decreasing eps, then polishing the angles (quad_energy).
// keep_side: a free vertex may not move to a surface point whose normal turns by 90 deg or more
// (a jump across a thin part of the model, which the closest-point projection allows).
void minimize(QuadMesh& qm, const SurfaceConstraint& sc, const std::vector<int>& movable, int max_sweeps,
              bool keep_side) {
  std::set<int> quads;
  double len = 0.0;
  int nlen = 0;
  for (int v : movable)
    for (int qi : sc.vertex_quads(v)) quads.insert(qi);
  for (int v : movable)
    for (int w : sc.neighbours(v)) len += (pos(qm, w) - pos(qm, v)).norm(), ++nlen;
  len /= std::max(1, nlen);
  if (!(len > 0)) return;
  std::vector<Vec3> normal(qm.num_quads(), Vec3::Zero());
  // keep_side: vertices at mesh vertices (cones among them) only move within a flat neighbourhood
  // (surface normal within 10 deg of the one at the start): a cone at a spike tip stays.
  std::map<int, Vec3> start_normal;
  if (keep_side)
    for (int v : movable)
      if (!qm.vertex_source.empty() && qm.vertex_source[v] >= 0) start_normal[v] = sc.surface_normal(pos(qm, v));
  const double cos10 = std::cos(10.0 * M_PI / 180.0);
  for (double eps : {1e-1, 1e-2, 1e-3, 1e-4, 0.0}) {
    // Quad normals: the surface normal at the quad centre (the quad's own normal is meaningless
    // when it is collapsed), refreshed per level.
    for (int qi : quads) {
      const auto& q = qm.quads[qi];
      const Vec3 c = 0.25 * (pos(qm, q[0]) + pos(qm, q[1]) + pos(qm, q[2]) + pos(qm, q[3]));
      normal[qi] = sc.surface_normal(c);
    }
    for (int sweep = 0; sweep < max_sweeps; ++sweep) {
      bool moved = false;
      double gain = 0.0, total = 0.0;  // energy decrease and energy of the moved vertices' quads
      for (int v : movable) {
        const Vec3 x = pos(qm, v);
        auto energy = [&](const Vec3& y) {
          double e = 0.0;
          for (int qi : sc.vertex_quads(v)) e += quad_energy(qm, qi, v, y, normal[qi], eps, len * len);
          return e;
        };
        const double e0 = energy(x);
        if (!std::isfinite(e0)) continue;  // polishing: this vertex's quads are not all valid
        double lv = 0.0;
        for (int w : sc.neighbours(v)) lv += (pos(qm, w) - x).norm();
        lv /= std::max<size_t>(1, sc.neighbours(v).size());
        const Vec3 n = sc.surface_normal(x);
        if (n.isZero()) continue;
        const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
        Vec3 best = x;
        double best_e = e0;
        for (double s : {0.25, 0.1, 0.03, 0.01})
          for (int k = 0; k < 12; ++k) {
            const double a = 2.0 * M_PI * k / 12.0;
            const Vec3 y = sc.project(v, x + s * lv * (std::cos(a) * t1 + std::sin(a) * t2));
            if (keep_side && sc.kind(v) == SurfaceConstraint::free && !(sc.surface_normal(y).dot(n) > 0)) continue;
            if (keep_side) {
              const auto it = start_normal.find(v);
              if (it != start_normal.end() && !(sc.surface_normal(y).dot(it->second) > cos10)) continue;
            }
            const double e = energy(y);
            if (e < best_e) best_e = e, best = y;
          }
        total += e0;
        if (best_e < e0 * (1.0 - 1e-9)) {
          qm.vertices.row(v) = best.transpose();
          moved = true;
          gain += e0 - best_e;
        }
      }
      if (!moved || gain < 1e-4 * total) break;  // converged at this level
    }
  }
}

}  // namespace

RelaxReport relax_collapsed_quads(QuadMesh& qm, const core::Mesh& surface,
                                  const std::vector<char>& surface_edge_feature,
                                  const std::vector<int>& fixed_surface_vertices, const RelaxOptions& options) {
  RelaxReport rep;
  const MeshQuality q0 = quality(qm);
  rep.inverted_before = rep.inverted_after = q0.inverted;
  rep.min_scaled_jacobian_before = rep.min_scaled_jacobian_after = q0.min_sj;
  auto below = [&](double t) {
    std::vector<int> out;
    for (int qi = 0; qi < qm.num_quads(); ++qi)
      if (quad_sj(qm, qi) < t) out.push_back(qi);
    return out;
  };
  rep.seed_quads = static_cast<int>(below(options.threshold).size());
  if (rep.seed_quads == 0) return rep;
  const SurfaceConstraint sc_cones(qm, surface, surface_edge_feature, fixed_surface_vertices, !options.move_cones);
  if (!sc_cones.has_surface()) return rep;
  const SurfaceConstraint* scp = &sc_cones;
  const Eigen::MatrixX3d original = qm.vertices;
  auto grow = [&](std::set<int> region, int rings) {
    for (int r = 0; r < rings; ++r) {
      std::set<int> grown = region;
      for (int v : region)
        for (int w : scp->neighbours(v)) grown.insert(w);
      region.swap(grown);
    }
    return region;
  };

  // Relaxes the region around `seed_quads` (1..max_rings rings from the same start) and keeps the
  // best result by the rule of relax_collapsed.h, judged on `judged` (empty: the whole mesh), with
  // a worst scaled Jacobian of at least `guard`. Returns the rings kept (0: none).
  auto relax_region = [&](const std::vector<int>& seed_quads, const std::vector<int>& judged, double guard,
                          bool keep_side) {
    auto judge = [&]() { return judged.empty() ? quality(qm) : quality(qm, judged); };
    std::set<int> region;
    for (int qi : seed_quads)
      for (int v : qm.quads[qi]) region.insert(v);
    const Eigen::MatrixX3d start = qm.vertices;
    Eigen::MatrixX3d best = start;
    const MeshQuality q_start = judge();
    MeshQuality best_q = q_start;
    int kept = 0;
    for (int rings = 1; rings <= options.max_rings; ++rings) {
      region = grow(region, 1);
      qm.vertices = start;
      std::vector<int> movable;
      for (int v : region)
        if (scp->kind(v) != SurfaceConstraint::fixed) movable.push_back(v);
      // Sweep order by position, not by vertex id: the same geometry relaxes the same way whatever
      // the numbering (extract numbers grid vertices by chart).
      std::sort(movable.begin(), movable.end(), [&](int a, int b) {
        const Vec3 pa = pos(qm, a), pb = pos(qm, b);
        return std::lexicographical_compare(pa.data(), pa.data() + 3, pb.data(), pb.data() + 3);
      });
      minimize(qm, *scp, movable, options.max_sweeps, keep_side);
      const MeshQuality q = judge();
      core::log_debug("extract: relax " + std::to_string(rings) + " ring(s), " + std::to_string(movable.size()) +
                      " movable vertices: min scaled Jacobian " + std::to_string(q.min_sj) + ", inverted " +
                      std::to_string(q.inverted) + ", corner deviation sum " + std::to_string(q.deviation_sum) +
                      " deg (before " + std::to_string(q_start.deviation_sum) + ")");
      if (q.min_sj >= guard && q.better_than(best_q, options.accept_floor)) {
        best = qm.vertices;
        best_q = q;
        kept = rings;
      }
    }
    qm.vertices = best;
    return kept;
  };

  // Pass 1: the collapsed quads (below accept_floor) together, judged on the whole mesh.
  const std::vector<int> collapsed = below(options.accept_floor);
  if (!collapsed.empty()) {
    ++rep.clusters;
    const int kept = relax_region(collapsed, {}, -1e300, false);
    rep.rings = std::max(rep.rings, kept);
    rep.clusters_relaxed += kept > 0;
  }

  // Pass 2: the quads still below the threshold, in clusters (seeds whose largest regions share a
  // vertex), each judged on the quads it can change; a cluster whose worst quad is at or above
  // accept_floor may not lower it (it trades angles for nothing worse).
  const std::vector<int> seeds = below(options.threshold);
  const int ns = static_cast<int>(seeds.size());
  std::vector<int> parent(ns);
  for (int i = 0; i < ns; ++i) parent[i] = i;
  std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  std::vector<std::set<int>> reach(ns);
  std::map<int, int> claimed;  // vertex -> a seed whose largest region holds it
  for (int i = 0; i < ns; ++i) {
    reach[i] = grow(std::set<int>(qm.quads[seeds[i]].begin(), qm.quads[seeds[i]].end()), options.max_rings);
    for (int v : reach[i]) {
      const auto [it, fresh] = claimed.emplace(v, i);
      if (!fresh) parent[find(i)] = find(it->second);
    }
  }
  std::map<int, std::vector<int>> members;
  for (int i = 0; i < ns; ++i) members[find(i)].push_back(i);
  struct Cluster {
    std::vector<int> seed_quads;
    std::vector<int> judged;
    double min_sj = 1.0;
    Vec3 key;
  };
  std::vector<Cluster> clusters;
  for (const auto& [root, list] : members) {
    Cluster c;
    std::set<int> judged;
    for (int i : list) {
      c.seed_quads.push_back(seeds[i]);
      c.min_sj = std::min(c.min_sj, quad_sj(qm, seeds[i]));
      for (int v : reach[i])
        for (int qi : scp->vertex_quads(v)) judged.insert(qi);
    }
    c.judged.assign(judged.begin(), judged.end());
    c.key = pos(qm, qm.quads[c.seed_quads.front()][0]);
    clusters.push_back(std::move(c));
  }
  // Worst first; ties by position (the numbering of grid vertices follows the charts).
  std::sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) {
    if (a.min_sj != b.min_sj) return a.min_sj < b.min_sj;
    return std::lexicographical_compare(a.key.data(), a.key.data() + 3, b.key.data(), b.key.data() + 3);
  });
  for (const Cluster& c : clusters) {
    ++rep.clusters;
    const MeshQuality qc = quality(qm, c.judged);
    const int kept =
        relax_region(c.seed_quads, c.judged, qc.min_sj >= options.accept_floor ? qc.min_sj : -1e300, true);
    rep.rings = std::max(rep.rings, kept);
    rep.clusters_relaxed += kept > 0;
  }

  const MeshQuality qe = quality(qm);
  rep.inverted_after = qe.inverted;
  rep.min_scaled_jacobian_after = qe.min_sj;
  for (int v = 0; v < qm.num_vertices(); ++v) {
    const double d = (qm.vertices.row(v) - original.row(v)).norm();
    rep.vertices_moved += d > 0;
    rep.max_displacement = std::max(rep.max_displacement, d);
  }
  return rep;
}

}  // namespace rsp::extract
