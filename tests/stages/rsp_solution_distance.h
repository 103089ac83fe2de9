// Max difference between two rsp solutions modulo the frame symmetry theta -> theta + k pi/2,
// v -> (-1)^k v, with k from the mean theta difference (initialization-independence tests, paper 6.2).
#pragma once
#include <algorithm>
#include <cmath>

#include "stages/rsp/rsp_solver.h"

namespace rsp::testing {

inline double solution_distance(const stages::RspSolution& a, const stages::RspSolution& b) {
  double mean = 0;
  for (size_t f = 0; f < a.theta.size(); ++f) mean += (a.theta[f] - b.theta[f]) / a.theta.size();
  const long k = std::lround(mean / (M_PI / 2));
  const double vs = k % 2 ? -1.0 : 1.0;
  double d = 0;
  for (size_t v = 0; v < a.u.size(); ++v) d = std::max({d, std::abs(a.u[v] - b.u[v]), std::abs(a.v[v] - vs * b.v[v])});
  for (size_t f = 0; f < a.theta.size(); ++f) d = std::max(d, std::abs(a.theta[f] - k * M_PI / 2 - b.theta[f]));
  return d;
}

}  // namespace rsp::testing
