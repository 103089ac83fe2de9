// Extra generated meshes for the features / frame_field tests (closed, manifold, ccw outward).
#pragma once
#include <vector>

#include "core/mesh.h"

namespace rsp::testing {

// Boundary surface of a set of unit voxels (occupancy[x + nx * (y + ny * z)] != 0), every exposed
// voxel face an n x n grid of quads split in two. The voxel set must not have edge- or
// vertex-only contacts (the surface would be non-manifold). `smoothing_iterations` uniform
// Laplacian steps (factor 0.5) round it off; 0 keeps the sharp 90 degree edges.
core::Mesh make_voxel_surface(const std::vector<char>& occupancy, int nx, int ny, int nz, int n,
                              int smoothing_iterations = 0);

// Genus-2 closed surface: a 5 x 3 x 1 voxel slab with holes at voxels (1,1) and (3,1).
core::Mesh make_voxel_double_torus(int n, int smoothing_iterations = 0);

// Minimal ASCII OFF reader (triangles only) for shared-data meshes when core::read_mesh is absent.
core::Mesh read_off_triangles(const char* path);

}  // namespace rsp::testing
