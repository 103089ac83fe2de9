// Synthetic exactly seamless maps for the quantize tests (design/QUANTIZE_EXTRACT.md 8.2).
#pragma once
#include <cstdint>

#include "core/mesh.h"
#include "quantize/seamless_map.h"

namespace rsp::testing {

// Planar grid [0, width] x [0, height] (core::make_grid) with uv = uv_scale * (x, y). If chart_seed
// != 0 every face chart is replaced by i^k_f uv + t_f (random k_f, random real t_f) and the edge
// rotations record the jumps. If feature_row is in 1..n_y-1 the grid line y = feature_row *
// height / n_y is flagged as a feature (requires jitter = 0). Rectangle corners get index +1/4.
quantize::SeamlessMap make_grid_seamless_map(int n_x, int n_y, double width, double height, double uv_scale,
                                             std::uint32_t chart_seed = 0, double jitter = 0.0,
                                             int feature_row = -1);

// Flat torus: an n x m periodic grid embedded as a round torus, uv = uv_scale * (a i / n, b j / m)
// per corner (unwrapped), so transitions are the translations (uv_scale a, 0) and (0, uv_scale b).
quantize::SeamlessMap make_flat_torus_seamless_map(int n, int m, double a, double b, double uv_scale);

// Box with half-extents `half` (core::make_cube(n) scaled), each box face charted by its own plane
// coordinates times uv_scale; 90 degree transitions across the box edges; 8 cones of index +1/4.
// With sharp_features the 12 box edges are flagged as features.
quantize::SeamlessMap make_box_seamless_map(int n, const Eigen::Vector3d& half, double uv_scale,
                                            bool sharp_features = false);

// 10 x 10 grid of [0, 10]^2 with uv = 0.3 (x, y) and feature lines y = 2 (row 2) and y = 3: two
// feature lines 0.3 uv units apart, whose strip the plain rounding at uv scale 1 collapses (quantize
// retry and time-cap tests).
quantize::SeamlessMap make_thin_strip_seamless_map();

// Rotation per edge from the corner uvs (best quarter turn between the two edge vectors).
std::vector<int> infer_edge_rotations(const core::Mesh& mesh, const std::vector<Eigen::Vector2d>& corner_uv);

}  // namespace rsp::testing
