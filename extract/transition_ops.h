// Exact arithmetic on integer grid transitions x -> i^r x + t (design/QUANTIZE_EXTRACT.md 2.4).
// Rotations are swaps and negations, so they are exact on doubles as well as on integers.
#pragma once
#include <Eigen/Core>
#include <cstdint>

#include "quantize/integer_grid_map.h"

namespace rsp::extract {

using quantize::GridTransition;

// Integer uv point (grid point) or integer vector.
struct IVec2 {
  std::int64_t u = 0, v = 0;
  bool operator==(const IVec2& o) const { return u == o.u && v == o.v; }
  bool operator!=(const IVec2& o) const { return !(*this == o); }
  IVec2 operator+(const IVec2& o) const { return {u + o.u, v + o.v}; }
  IVec2 operator-(const IVec2& o) const { return {u - o.u, v - o.v}; }
  Eigen::Vector2d to_double() const { return {static_cast<double>(u), static_cast<double>(v)}; }
};

inline int mod4(int r) { return ((r % 4) + 4) % 4; }

// i^r * p (ccw quarter turns).
inline IVec2 rotate(const IVec2& p, int r) {
  switch (mod4(r)) {
    case 1: return {-p.v, p.u};
    case 2: return {-p.u, -p.v};
    case 3: return {p.v, -p.u};
    default: return p;
  }
}
inline Eigen::Vector2d rotate(const Eigen::Vector2d& p, int r) {
  switch (mod4(r)) {
    case 1: return {-p.y(), p.x()};
    case 2: return {-p.x(), -p.y()};
    case 3: return {p.y(), -p.x()};
    default: return p;
  }
}

// Unit step of direction index k: 0 = +u, 1 = +v, 2 = -u, 3 = -v (ccw order).
inline IVec2 unit_step(int k) { return rotate(IVec2{1, 0}, k); }

inline IVec2 apply(const GridTransition& t, const IVec2& p) {
  return rotate(p, t.rotation) + IVec2{t.tu, t.tv};
}
// Exact whenever the result is representable (consistent truncation guarantees it).
inline Eigen::Vector2d apply(const GridTransition& t, const Eigen::Vector2d& p) {
  const Eigen::Vector2d q = rotate(p, t.rotation);
  return {q.x() + static_cast<double>(t.tu), q.y() + static_cast<double>(t.tv)};
}

// a o b: first b, then a.
inline GridTransition compose(const GridTransition& a, const GridTransition& b) {
  const IVec2 t = apply(a, IVec2{b.tu, b.tv});
  return {mod4(a.rotation + b.rotation), t.u, t.v};
}
inline GridTransition inverse(const GridTransition& t) {
  const IVec2 m = rotate(IVec2{-t.tu, -t.tv}, -t.rotation);
  return {mod4(-t.rotation), m.u, m.v};
}
inline bool is_identity(const GridTransition& t) {
  return mod4(t.rotation) == 0 && t.tu == 0 && t.tv == 0;
}

}  // namespace rsp::extract
