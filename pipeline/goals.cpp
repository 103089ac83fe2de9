#include "pipeline/goals.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace rsp::pipeline {

DerivedGoals derive_goals(const TargetSpec& target, double surface_area) {
  RSP_ASSERT(surface_area > 0 && std::isfinite(surface_area), "surface area must be positive, got " << surface_area);
  DerivedGoals g;
  g.surface_area = surface_area;
  if (target.kind == TargetSpec::Kind::faces) {
    g.faces = target.faces;
    g.edge_length = std::sqrt(surface_area / double(target.faces));
  } else {
    g.edge_length = target.edge_length;
    g.faces = std::max<std::int64_t>(1, std::llround(surface_area / (target.edge_length * target.edge_length)));
  }
  g.edge_length_normalized = g.edge_length / std::sqrt(surface_area);
  return g;
}

std::string describe_goals(const DerivedGoals& g) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld quads, edge length %.6g (normalized %.6g; surface area %.6g)",
                static_cast<long long>(g.faces), g.edge_length, g.edge_length_normalized, g.surface_area);
  return buf;
}

}  // namespace rsp::pipeline
