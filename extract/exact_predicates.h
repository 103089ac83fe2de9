// Exact 2D orientation on doubles (CGAL filtered exact predicate; design/QUANTIZE_EXTRACT.md 2.12).
#pragma once
#include <Eigen/Core>

namespace rsp::extract {

// Sign of the signed area of (a, b, c): +1 ccw (c left of a->b), -1 cw, 0 collinear. Exact.
int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

}  // namespace rsp::extract
