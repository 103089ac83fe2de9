// Generated meshes for tests and benchmarks (all ccw about the outward normal, manifold).
#pragma once
#include "core/mesh.h"

namespace rsp::core {

// Icosahedron subdivided `levels` times, projected on the unit sphere: 20 * 4^levels faces.
Mesh make_icosphere(int levels);
// Torus with `n_major` x `n_minor` quads split in two triangles (radii R > r > 0).
Mesh make_torus(int n_major, int n_minor, double major_radius = 1.0, double minor_radius = 0.4);
// Open cylinder (two boundary loops), `n_around` x `n_height` quads, radius 1, height `height`.
Mesh make_open_cylinder(int n_around, int n_height, double height = 2.0);
// Planar unit disk (one boundary loop) with `n_rings` rings, the k-th ring with 6k vertices.
Mesh make_disk(int n_rings);
// Planar grid on [0, width] x [0, height] in the z = 0 plane, n_x x n_y quads split in two;
// `jitter` moves interior vertices by up to jitter * cell size (deterministic).
Mesh make_grid(int n_x, int n_y, double width = 1.0, double height = 1.0, double jitter = 0.0);
// Axis-aligned cube [-1, 1]^3 with each face an n x n grid (closed, 12 sharp edges, 8 corners).
Mesh make_cube(int n);
// The cube of make_cube(n) projected on the unit sphere ("spherified cube").
Mesh make_spherified_cube(int n);

}  // namespace rsp::core
