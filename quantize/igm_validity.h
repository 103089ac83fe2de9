// Validity checker of an integer-grid map (QUANTIZE_EXTRACT.md 3.2, 8.1 "IGM"), used by the
// quantize stage and by every quantize test. All combinatorial tests are exact.
#pragma once
#include <string>
#include <vector>

#include "quantize/integer_grid_map.h"

namespace rsp::quantize {

struct IgmValidity {
  bool valid = false;              // every count below is 0 and the area is integral
  int num_inexact_transitions = 0; // interior edges whose two endpoints are not mapped exactly by
                                   // uv' = i^r uv + t (t integer by type)
  int num_bad_rotations = 0;       // transition rotation outside 0..3
  int num_non_integer_cones = 0;   // cone corners (index != 0) with a non-integer coordinate
  int num_unaligned_features = 0;  // feature/boundary edges not on a u- or v-iso-line in their chart
  int num_non_integer_features = 0;// aligned feature/boundary edges whose iso-value is not integer
  int num_non_positive_faces = 0;  // faces with exact orient2d <= 0
  int num_negative_faces = 0;      // of which strictly negative
  int num_collinear_faces = 0;     // of which zero area with three distinct (collinear) corners and
                                   // no cone corner: accepted with accept_collinear (extract handles
                                   // them exactly)
  int num_coincident_faces = 0;    // of which two or three corners coincide (never accepted)
  int num_bad_angle_sums = 0;      // vertices whose uv angle sum differs from the cone index
  double uv_area = 0.0;            // sum of signed uv areas (= expected quad count for an IGM)
  double uv_area_deviation = 0.0;  // |uv_area - round(uv_area)|
  long long expected_quads = 0;    // round(uv_area)
  std::vector<std::string> messages;  // first few problems, human readable

  std::string summary() const;
};

// tolerance_area: allowed |uv_area - round(uv_area)| (floating point sum of exact-ish areas).
// accept_collinear: zero-area faces with three distinct collinear corners do not invalidate the map
// (a limit of positive triangles: the vertex angle sums, with 0 / pi at their corners, must still
// match the cone indices; extract traces through them, issue 5 / note3); coincident corners,
// collinear faces with a cone corner (a closed cone sector) and negative faces always do.
IgmValidity check_integer_grid_map(const IntegerGridMap& igm, double tolerance_area = 1e-6,
                                   bool accept_collinear = false);

}  // namespace rsp::quantize
