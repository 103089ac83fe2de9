// Edge flips of cap triangles before feature detection (issue 8, RSP_MATH pitfall 8): an interior
// edge opposite a corner wider than obtuse_angle_deg is flipped when the two opposite angles sum
// to more than pi (the edge is not locally Delaunay), the two faces are nearly coplanar (dihedral
// <= max_dihedral_deg, the new pair oriented like the old one) and the edge is not protected (boundary or user
// edge). Such caps make the cotan weights of the rsp integrability rows strongly negative (cow.obj:
// corners up to 173 deg; the solve stalled at max|G| 1e-3). Vertices and their positions are kept;
// only the triangles of the flipped pairs change (in place, same face ids). Flips are taken widest
// corner first, ties by edge midpoint (geometry, not numbering), in sweeps until none is left.
#pragma once
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace rsp::stages {

// protected_pairs: undirected vertex pairs (min, max), sorted; never flipped. Returns the number of
// flips. obtuse_angle_deg >= 180 disables.
int flip_cap_edges(core::Mesh& mesh, const std::vector<std::pair<int, int>>& protected_pairs, double obtuse_angle_deg,
                   double max_dihedral_deg);

}  // namespace rsp::stages
