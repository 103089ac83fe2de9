// Local multi-vertex relaxation of collapsed or inverted quads (issue 6: M6 / S22 at valence-3
// cones, where the integer map squeezes whole cells onto a 3D sliver: the three quads at the cone
// have corner angles of about 0 degrees there, so no single-vertex move (untangle_quads.h) can open
// one quad without closing a neighbour). Connectivity never changes.
//
// Region: the movable vertices (surface_constraint.h: free ones on the surface, curve ones on their
// feature curve; feature corners and irregular curve vertices stay; interior cones off the feature
// curves move with move_cones, the caller leaves them off fixed_surface_vertices then) within `rings` quad-vertex
// rings of the bad quads (scaled Jacobian < `threshold`); nothing outside the region moves. The
// region's vertices minimize together (Gauss-Seidel, derivative-free tangent search projected back
// onto the surface / curve) an energy over the quads they touch, per quad corner (a, b the two
// edges, n the surface normal at the quad centre, D = (a x b).n):
// 1. untangling: the MIPS term (|a|^2 + |b|^2) / (2 chi(D, eps)), chi(D, eps) = (D + sqrt(D^2 +
//    eps^2)) / 2, defined for inverted corners and a barrier as eps decreases (Garanzha, Kaporin,
//    Kudryavtseva, Protais, Ray, Sokolov, "Foldover-free maps in 50 lines of code", SIGGRAPH 2021,
//    eq. 2-4), for eps = 1e-1 .. 1e-4 (times the squared mean edge length);
// 2. polishing: 1 / sin(corner angle) + 0.01 MIPS, infinite for D <= 0 (so a valid configuration
//    stays valid). The angle term does not penalize aspect: cells the map squeezes into a narrow
//    face (M6: a cone in a strip of the model 1.6 units high, edge length 2.3) stay squeezed
//    rectangles instead of trading right angles for aspect as MIPS alone does.
// Seeds whose largest regions touch form a cluster; clusters are relaxed one after the other (worst
// first), each judged on the quads it can change. Per cluster, region sizes 1..max_rings rings are
// tried from the same start; the result kept has the fewest inverted quads, then (all valid) the
// smallest sum of per-quad corner-angle deviations without a minimum scaled Jacobian below
// min(the other's, accept_floor), else the largest minimum scaled Jacobian. Nothing is kept unless
// it beats the unrelaxed cluster by that rule; a cluster whose worst quad is at or above
// accept_floor (seeded by a corner outside (10, 170) deg only) also keeps its minimum scaled Jacobian.
// Two passes: 1. the quads below accept_floor together, judged on the whole mesh (as before the
// clusters existed; cones may move); 2. the clusters of quads still below the threshold; there a
// free vertex may not move to where the surface normal turns by 90 deg or more, and a vertex at a
// mesh vertex (cones) only where it turns by less than 10 deg (a cone at a spike tip stays: moving
// it doubled the cow's Hausdorff distance; the S5 cones on a flat face move).
#pragma once
#include <vector>

#include "core/mesh.h"
#include "extract/quad_mesh.h"

namespace rsp::extract {

struct RelaxOptions {
  double threshold = 0.174;  // quads below this scaled Jacobian seed the region: sin 10 deg, so every
                            // planar quad with a corner outside (10, 170) deg (MAMBO S31 / M2 at 4k:
                            // 176 deg) is tried; those above accept_floor in pass 2 (see above)
  int max_rings = 4;        // region sizes tried: 1..max_rings rings around the seed quads
  int max_sweeps = 40;      // Gauss-Seidel sweeps per eps level
  bool move_cones = true;   // interior irregular vertices off the feature curves move too (a cone the
                            // map puts too close to a feature curve squeezes the cells between)
  double accept_floor = 0.05;  // a result whose worst quad stays at or above this may trade scaled
                            // Jacobian for smaller angle deviation (see the rule above)
};

struct RelaxReport {
  int seed_quads = 0;             // quads below the threshold before
  int inverted_before = 0, inverted_after = 0;  // scaled Jacobian < 0, whole mesh
  double min_scaled_jacobian_before = 1.0, min_scaled_jacobian_after = 1.0;  // whole mesh
  int rings = 0;                  // largest region size kept over the clusters (0: nothing kept)
  int clusters = 0;               // groups of seeds relaxed together (largest regions touching)
  int clusters_relaxed = 0;       // of those, with a kept result
  int vertices_moved = 0;
  double max_displacement = 0.0;  // user units
};

// Same arguments as untangle_inverted_quads (untangle_quads.h). Moves qm.vertices in place (a moved
// cone keeps its vertex_source: it still stands for that cone); does nothing when no quad is below
// the threshold.
RelaxReport relax_collapsed_quads(QuadMesh& qm, const core::Mesh& surface,
                                  const std::vector<char>& surface_edge_feature,
                                  const std::vector<int>& fixed_surface_vertices, const RelaxOptions& options = {});

}  // namespace rsp::extract
