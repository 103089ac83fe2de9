// Synthetic integer-grid maps with exactly known extraction results (design/QUANTIZE_EXTRACT.md 8.2).
// The uvs are built from the geometry directly; transitions are recovered from the uvs by
// compute_transitions_from_uv (independent of the extract code under test).
#pragma once
#include <cstdint>

#include "quantize/integer_grid_map.h"

namespace rsp::testing {

// Planar [0,1]^2 grid mesh (n_mesh x n_mesh cells split in two, interior vertices jittered by
// `jitter` cells) with uv = scale * (x, y): exactly scale^2 quads. Boundary edges are features;
// the 4 corners have boundary cone index 1/4 (uv angle pi/2).
quantize::IntegerGridMap make_planar_grid_igm(int n_mesh, int scale, double jitter = 0.0);

// Cube [-1,1]^3 (make_cube(n_mesh)) with one chart per cube face, uv in [0, scale]^2, 90-degree
// transitions across cube edges, 8 cones of index +1/4, the 12 cube edges as features:
// exactly 6 scale^2 quads with 8 valence-3 vertices.
quantize::IntegerGridMap make_cube_igm(int n_mesh, int scale);

// Torus (make_torus(n_major, n_minor)) with uv = (a * i / n_major, b * j / n_minor) unwrapped per
// face: periodic translation transitions (a, 0), (0, b); exactly a * b quads, chi = 0.
quantize::IntegerGridMap make_torus_igm(int n_major, int n_minor, int a, int b);

// Replaces every face chart by R^{k_f} uv + t_f (random k_f in 0..3, integer |t_f| <= 7) and
// recomputes the transitions: the same map in different charts.
void randomize_charts(quantize::IntegerGridMap& igm, std::uint32_t seed);

// Adds uniform noise of amplitude `amplitude` to every corner uv independently.
void add_uv_noise(quantize::IntegerGridMap& igm, double amplitude, std::uint32_t seed);

// Moves the uv of mesh vertex v (in every corner chart) by `delta` given in the chart of its first
// ring corner (rotated into the other charts); used to create folds.
void move_vertex_uv(quantize::IntegerGridMap& igm, int v, double du, double dv);

// Transition per edge from the corner uvs: rotation from the edge vectors, integer translation
// rounded from the first endpoint (QEx 2.4 convention: chart(face(h0)) -> chart(face(h1))).
void compute_transitions_from_uv(quantize::IntegerGridMap& igm);

}  // namespace rsp::testing
