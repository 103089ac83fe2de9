#include "quantize/angle_sums.h"

#include <cmath>

#include "core/exact_predicates.h"

namespace rsp::quantize {

using Eigen::Vector2d;

std::vector<double> vertex_angle_sums(const core::HalfedgeMesh& topo, const std::vector<Vector2d>& uv) {
  std::vector<double> sum(topo.num_vertices(), 0.0);
  for (int f = 0; f < topo.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int h = 3 * f + c;
      const Vector2d e1 = uv[3 * f + (c + 1) % 3] - uv[h], e2 = uv[3 * f + (c + 2) % 3] - uv[h];
      sum[topo.from(h)] += std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
    }
  return sum;
}

double expected_angle_sum(const core::HalfedgeMesh& topo, const std::vector<int>& q, int v) {
  return ((topo.is_boundary_vertex(v) ? 2 : 4) - q[v]) * M_PI / 2;
}

AngleSumCensus angle_sum_census(const core::HalfedgeMesh& topo, const std::vector<Vector2d>& uv,
                                const std::vector<int>& q) {
  AngleSumCensus c;
  const std::vector<double> sum = vertex_angle_sums(topo, uv);
  std::vector<char> near_fold(topo.num_vertices(), 0);
  for (int f = 0; f < topo.num_faces(); ++f)
    if (core::orient2d_sign(uv[3 * f], uv[3 * f + 1], uv[3 * f + 2]) <= 0) {
      ++c.num_non_positive_faces;
      for (int k = 0; k < 3; ++k) near_fold[topo.from(3 * f + k)] = 1;
    }
  for (int v = 0; v < topo.num_vertices(); ++v) {
    if (topo.is_isolated_vertex(v)) continue;
    const double d = sum[v] - expected_angle_sum(topo, q, v);
    c.max_abs_deviation = std::max(c.max_abs_deviation, std::abs(d));
    if (std::abs(d) <= 0.25 * M_PI) continue;
    c.bad_vertices.push_back(v);
    c.deviation_turns.push_back(static_cast<int>(std::lround(d / (2 * M_PI))));
    c.bad_away_from_folds += !near_fold[v];
  }
  return c;
}

}  // namespace rsp::quantize
