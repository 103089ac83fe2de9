// Exact geometric predicates for combinatorial decisions (flips, validity of integer-grid maps).
// Implemented with CGAL's filtered exact predicates (Epick kernel).
#pragma once
#include <Eigen/Core>

namespace rsp::core {

// Sign of det[b - a, c - a]: +1 counter-clockwise, -1 clockwise, 0 exactly collinear.
// Exact for all finite doubles.
int orient2d_sign(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

}  // namespace rsp::core
