// Integer-grid maps whose extracted quads are distorted in 3D by a known smooth warp, for the
// smoothing tests of stage `extract` (extract/smooth.h).
#pragma once
#include "quantize/integer_grid_map.h"

namespace rsp::testing {

// make_planar_grid_igm(n_mesh, scale) with uv = scale (x + w, y + w), w = amplitude sin(pi x) sin(pi y):
// the same s^2 quads (w vanishes on the boundary, the map stays injective for amplitude < 0.2),
// but in 3D the grid lines are bent, so the quads' corner angles deviate from 90 degrees.
quantize::IntegerGridMap make_warped_planar_igm(int n_mesh, int scale, double amplitude);

// The same warp on a cylinder-like bent sheet: the plane [0,1]^2 mapped to z = bend * x^2
// (a curved surface; the extracted quads lie on it exactly).
quantize::IntegerGridMap make_warped_bent_igm(int n_mesh, int scale, double amplitude, double bend);

}  // namespace rsp::testing
