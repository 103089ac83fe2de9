#include "core/exact_predicates.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace rsp::core {

int orient2d_sign(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const K::Point_2 pa(a.x(), a.y()), pb(b.x(), b.y()), pc(c.x(), c.y());
  return static_cast<int>(CGAL::orientation(pa, pb, pc));
}

}  // namespace rsp::core
