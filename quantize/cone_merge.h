// Merging cones that the rounding put onto one grid point (QUANTIZE_EXTRACT.md 3.2 "singularity
// separation", 7 level 2): an interior edge whose two endpoints are cones with equal uv makes its
// two triangles degenerate whatever else moves. When the two cones cancel or combine into a cone of
// index -1/4..+1/4 (valence 5..3) the edge is collapsed instead: the merged vertex keeps the first
// endpoint's position and gets the summed index, the two triangles disappear, the second endpoint
// stays as an isolated vertex (vertex ids are kept). The uv of every other corner is unchanged, so
// the map stays an IGM wherever it was one.
#pragma once
#include "quantize/integer_grid_map.h"

namespace rsp::quantize {

struct ConeMergeReport {
  int num_merged = 0;   // collapsed edges
  int num_skipped = 0;  // coincident cone pairs left alone (link condition, feature, boundary, index)
};

// Collapses every eligible coincident cone pair of `igm` in place.
ConeMergeReport merge_coincident_cones(IntegerGridMap& igm);

}  // namespace rsp::quantize
