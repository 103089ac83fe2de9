// Derived goals of a run (Instant Meshes style): target quad count and edge length, from the
// config's target and the input's surface area. Quads are assumed square: area ~ faces * length^2.
#pragma once
#include <cstdint>
#include <string>

#include "pipeline/config.h"

namespace rsp::pipeline {

struct DerivedGoals {
  std::int64_t faces = 0;             // target quad count
  double edge_length = 0.0;           // target edge length, user units
  double edge_length_normalized = 0;  // same on the area-1 mesh the stages compute on
  double surface_area = 0.0;          // input surface area, user units
};

DerivedGoals derive_goals(const TargetSpec& target, double surface_area);
std::string describe_goals(const DerivedGoals& goals);  // "3000 quads, edge length 0.0213 (area 1.36)"

}  // namespace rsp::pipeline
