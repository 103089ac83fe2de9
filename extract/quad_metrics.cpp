#include "extract/quad_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/halfedge.h"
#include "extract/aabb_types.h"

namespace rsp::extract {
namespace {

using namespace aabb;  // K, Point, Triangle, Segment, TriTree, SegTree, to_point (aabb_types.h)


struct OneSided {
  double max = 0.0, mean = 0.0;
};

// Lattice resolution per triangle for spacing h (k = 1: the corners only).
int lattice_k(const Triangle& t, double h, int max_per_tri) {
  const double longest = std::sqrt(std::max({CGAL::squared_distance(t[0], t[1]), CGAL::squared_distance(t[1], t[2]),
                                             CGAL::squared_distance(t[2], t[0])}));
  int k = std::max(1, static_cast<int>(std::ceil(longest / h)));
  while (k > 1 && (k + 1) * (k + 2) / 2 > max_per_tri) --k;
  return k;
}

// Samples every triangle of `from` on a barycentric lattice plus its centroid (spacing h, widened
// until at most max_samples points) and measures the distance to `to`; area-weighted mean.
OneSided one_sided(const std::vector<Triangle>& from, const TriTree& to, double h, int max_per_tri, long long max_samples) {
  for (int round = 0; round < 8; ++round) {
    long long total = 0;
    for (const Triangle& t : from) {
      const int k = lattice_k(t, h, max_per_tri);
      total += (k + 1) * (k + 2) / 2 + 1;
    }
    if (total <= max_samples) break;
    h *= std::sqrt(static_cast<double>(total) / max_samples);
  }
  OneSided r;
  double area_sum = 0.0, weighted = 0.0;
  for (const Triangle& t : from) {
    const double area = std::sqrt(std::max(0.0, t.squared_area()));
    const int k = lattice_k(t, h, max_per_tri);
    double local_sum = 0.0;
    int count = 0;
    auto sample = [&](double a, double b) {
      const double c = 1.0 - a - b;
      const Point p(a * t[0].x() + b * t[1].x() + c * t[2].x(), a * t[0].y() + b * t[1].y() + c * t[2].y(),
                    a * t[0].z() + b * t[1].z() + c * t[2].z());
      const double d = std::sqrt(to.squared_distance(p));
      r.max = std::max(r.max, d);
      local_sum += d;
      ++count;
    };
    for (int i = 0; i <= k; ++i)
      for (int j = 0; i + j <= k; ++j) sample(static_cast<double>(i) / k, static_cast<double>(j) / k);
    sample(1.0 / 3.0, 1.0 / 3.0);
    weighted += area * local_sum / count;
    area_sum += area;
  }
  r.mean = area_sum > 0 ? weighted / area_sum : 0.0;
  return r;
}

double percentile_nearest_rank(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const int idx = std::clamp(static_cast<int>(std::ceil(p * sorted.size())) - 1, 0, static_cast<int>(sorted.size()) - 1);
  return sorted[idx];
}

}  // namespace

double quad_scaled_jacobian(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& p3) {
  const Eigen::Vector3d* P[4] = {&p0, &p1, &p2, &p3};
  Eigen::Vector3d n = (p2 - p0).cross(p3 - p1);  // Verdict's principal-axes normal (up to a factor 2)
  n = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : n;
  double sj = 1.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d a = *P[(i + 1) % 4] - *P[i], b = *P[(i + 3) % 4] - *P[i];
    const double la = a.norm(), lb = b.norm();
    sj = std::min(sj, la > 0 && lb > 0 ? a.cross(b).dot(n) / (la * lb) : -1.0);
  }
  return sj;
}

QuadMetrics compute_quad_metrics(const QuadMesh& qm, const core::Mesh& input, const std::vector<char>& input_edge_feature,
                                 const MetricsOptions& options) {
  QuadMetrics m;
  const core::HalfedgeMesh topo(input.triangles, input.num_vertices());
  if (!input_edge_feature.empty() && static_cast<int>(input_edge_feature.size()) != topo.num_edges())
    throw core::Error(core::ErrorCode::bad_input_data, "metrics: input_edge_feature has " +
                                                           std::to_string(input_edge_feature.size()) +
                                                           " entries, the input mesh has " +
                                                           std::to_string(topo.num_edges()) + " edges");
  m.euler_input = topo.euler_characteristic();
  m.boundary_loops_input = topo.num_boundary_loops();
  const Eigen::Vector3d lo = input.vertices.colwise().minCoeff(), hi = input.vertices.colwise().maxCoeff();
  m.bbox_diagonal = (hi - lo).norm();
  const double diag = m.bbox_diagonal > 0 ? m.bbox_diagonal : 1.0;

  // Counts and topology.
  const QuadMeshCheck check = check_quad_mesh(qm);
  m.num_faces = qm.num_quads();
  m.target_faces = options.target_faces;
  m.face_count_ratio = options.target_faces > 0 ? static_cast<double>(m.num_faces) / options.target_faces : 0.0;
  m.euler_output = check.euler_characteristic;
  m.boundary_loops_output = check.num_boundary_loops;
  int good = 0;
  for (const auto& q : qm.quads) {
    std::array<int, 4> s = q;
    std::sort(s.begin(), s.end());
    good += std::adjacent_find(s.begin(), s.end()) == s.end();
  }
  m.quad_fraction = m.num_faces > 0 ? static_cast<double>(good) / m.num_faces : 0.0;
  std::vector<char> used(qm.num_vertices(), 0);
  for (const auto& q : qm.quads)
    for (int v : q) used[v] = 1;
  for (int v = 0; v < qm.num_vertices(); ++v) {
    if (!used[v]) continue;
    ++m.num_vertices;
    if (check.on_boundary[v]) {
      ++m.boundary_vertices;
      m.boundary_irregular += check.valence[v] != 3;
    } else {
      ++m.interior_vertices;
      m.interior_irregular += check.valence[v] != 4;
    }
  }

  // Corner angles and scaled Jacobians.
  const double bin = options.histogram_bin_degrees > 0 ? options.histogram_bin_degrees : 5.0;
  m.angle_histogram_bin_degrees = bin;
  m.angle_deviation_histogram.assign(static_cast<int>(std::ceil(90.0 / bin - 1e-9)), 0);
  std::vector<double> dev;
  dev.reserve(qm.quads.size());
  double sj_sum = 0.0;
  m.scaled_jacobian_min = qm.quads.empty() ? 0.0 : 1.0;
  for (const auto& q : qm.quads) {
    Eigen::Vector3d P[4];
    for (int i = 0; i < 4; ++i) P[i] = qm.vertices.row(q[i]).transpose();
    double worst = 0.0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d a = P[(i + 1) % 4] - P[i], b = P[(i + 3) % 4] - P[i];
      const double la = a.norm(), lb = b.norm();
      const double angle = la > 0 && lb > 0 ? std::acos(std::clamp(a.dot(b) / (la * lb), -1.0, 1.0)) * 180.0 / M_PI : 0.0;
      worst = std::max(worst, std::abs(angle - 90.0));
    }
    const double sj = quad_scaled_jacobian(P[0], P[1], P[2], P[3]);
    m.num_inverted_quads += sj < 0;
    dev.push_back(worst);
    const int b = std::min(static_cast<int>(worst / bin), static_cast<int>(m.angle_deviation_histogram.size()) - 1);
    ++m.angle_deviation_histogram[b];
    sj_sum += sj;
    m.scaled_jacobian_min = std::min(m.scaled_jacobian_min, sj);
  }
  if (!dev.empty()) {
    m.scaled_jacobian_mean = sj_sum / dev.size();
    m.angle_deviation_mean = std::accumulate(dev.begin(), dev.end(), 0.0) / dev.size();
    std::sort(dev.begin(), dev.end());
    const size_t n = dev.size();
    m.angle_deviation_median = n % 2 ? dev[n / 2] : 0.5 * (dev[n / 2 - 1] + dev[n / 2]);
    m.angle_deviation_p95 = percentile_nearest_rank(dev, 0.95);
    m.angle_deviation_max = dev.back();
  }

  // Two-sided distances.
  std::vector<Triangle> in_tris, quad_tris;
  for (int f = 0; f < input.num_faces(); ++f)
    in_tris.emplace_back(to_point(input.vertices.row(input.triangles(f, 0))),
                         to_point(input.vertices.row(input.triangles(f, 1))),
                         to_point(input.vertices.row(input.triangles(f, 2))));
  for (const auto& q : qm.quads) {
    const Point a = to_point(qm.vertices.row(q[0])), b = to_point(qm.vertices.row(q[1])),
                c = to_point(qm.vertices.row(q[2])), d = to_point(qm.vertices.row(q[3]));
    quad_tris.emplace_back(a, b, c);
    quad_tris.emplace_back(a, c, d);
  }
  if (!in_tris.empty() && !quad_tris.empty()) {
    TriTree in_tree(in_tris.begin(), in_tris.end()), quad_tree(quad_tris.begin(), quad_tris.end());
    in_tree.accelerate_distance_queries();
    quad_tree.accelerate_distance_queries();
    const double h = options.sample_spacing * diag;
    const OneSided qi = one_sided(quad_tris, in_tree, h, options.max_samples_per_triangle, options.max_distance_samples);
    const OneSided iq = one_sided(in_tris, quad_tree, h, options.max_samples_per_triangle, options.max_distance_samples);
    m.hausdorff_quad_to_input = qi.max / diag;
    m.hausdorff_input_to_quad = iq.max / diag;
    m.hausdorff = std::max(m.hausdorff_quad_to_input, m.hausdorff_input_to_quad);
    m.mean_distance = 0.5 * (qi.mean + iq.mean) / diag;
    for (int v = 0; v < qm.num_vertices(); ++v)
      if (used[v])
        m.vertex_distance_max =
            std::max(m.vertex_distance_max, std::sqrt(in_tree.squared_distance(to_point(qm.vertices.row(v)))) / diag);
  }

  // Feature coverage: sub-segments of input feature edges whose midpoint is near a quad edge.
  if (!input_edge_feature.empty()) {
    std::vector<Segment> quad_edges;
    for (const auto& q : qm.quads)
      for (int i = 0; i < 4; ++i) {
        const int a = q[i], b = q[(i + 1) % 4];
        if (a < b) quad_edges.emplace_back(to_point(qm.vertices.row(a)), to_point(qm.vertices.row(b)));
      }
    for (const auto& q : qm.quads)  // boundary edges appear once with a > b
      for (int i = 0; i < 4; ++i) {
        const int a = q[i], b = q[(i + 1) % 4];
        if (a > b && check.on_boundary[a] && check.on_boundary[b])
          quad_edges.emplace_back(to_point(qm.vertices.row(a)), to_point(qm.vertices.row(b)));
      }
    double covered = 0.0, total = 0.0;
    if (!quad_edges.empty()) {
      SegTree tree(quad_edges.begin(), quad_edges.end());
      tree.accelerate_distance_queries();
      const double tol = options.feature_tolerance * diag, h = options.sample_spacing * diag;
      for (int e = 0; e < topo.num_edges(); ++e) {
        if (!input_edge_feature[e]) continue;
        const int h0 = topo.edge_h0(e);
        const Eigen::Vector3d a = input.vertices.row(topo.from(h0)), b = input.vertices.row(topo.to(h0));
        const double len = (b - a).norm();
        const int pieces = std::max(1, std::min(1000, static_cast<int>(std::ceil(len / h))));
        for (int i = 0; i < pieces; ++i) {
          const Eigen::Vector3d p = a + (b - a) * ((i + 0.5) / pieces);
          if (std::sqrt(tree.squared_distance(to_point(p))) <= tol) covered += len / pieces;
        }
        total += len;
      }
    }
    m.feature_length = total;
    m.feature_coverage = total > 0 ? covered / total : 1.0;
  }
  return m;
}

}  // namespace rsp::extract
