// Exact quarter-turn rotations and chart transitions uv' = i^r uv + t (QUANTIZE_EXTRACT.md 2.4).
// Rotations are swaps and negations, hence exact in floating point.
#pragma once
#include <Eigen/Core>

namespace rsp::quantize {

inline int mod4(int r) { return ((r % 4) + 4) % 4; }

// i^r * uv (ccw quarter turns).
inline Eigen::Vector2d rotate_quarters(int r, const Eigen::Vector2d& p) {
  switch (mod4(r)) {
    case 1: return {-p.y(), p.x()};
    case 2: return {-p.x(), -p.y()};
    case 3: return {p.y(), -p.x()};
    default: return p;
  }
}

// 2x2 matrix of i^r acting on (u, v).
inline Eigen::Matrix2d rotation_matrix_quarters(int r) {
  Eigen::Matrix2d m;
  switch (mod4(r)) {
    case 1: m << 0, -1, 1, 0; break;
    case 2: m << -1, 0, 0, -1; break;
    case 3: m << 0, 1, -1, 0; break;
    default: m.setIdentity();
  }
  return m;
}

// Quarter turns r minimizing |target - i^r source| (QUANTIZE_EXTRACT.md 3.5 step 1).
inline int best_rotation(const Eigen::Vector2d& source, const Eigen::Vector2d& target) {
  int best = 0;
  double best_d = 1e300;
  for (int r = 0; r < 4; ++r) {
    const double d = (target - rotate_quarters(r, source)).squaredNorm();
    if (d < best_d) best_d = d, best = r;
  }
  return best;
}

}  // namespace rsp::quantize
