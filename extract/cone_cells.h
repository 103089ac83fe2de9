// Folded cells at valence-1 cones (design/QUANTIZE_EXTRACT.md 2.11 "faces with repeated vertices
// are split", 7 level 3). Internal to extract/.
//
// A cone of index +3/4 has a uv angle of pi/2: exactly one grid cell touches it, and the cell's two
// edges at the cone are glued to each other. Its face walk is [x, y, c, y] (c the cone, y the glued
// corner, x the opposite corner, two distinct parallel edges x-y). No pure quad mesh with distinct
// face vertices has a valence-1 vertex, so no extraction can keep that cell. QEx splits the walk at
// the repeated vertex: both pieces have <= 2 vertices and vanish, the parallel edges x-y merge and
// c is dropped (V, E, F drop by 1, 2, 1: the Euler characteristic stays). y is left with valence 2
// and x with 3; y then takes c's place (position and source vertex). In the cone's chart (the
// quarter plane with its two rays glued) this re-partitions the three cells at the cone into two
// convex quads (0,0) (2,0) (2,1) (1,1) and (0,0) (1,1) (1,2) (0,2) with a 45 degree corner at the
// cone: the +3/4 singularity becomes a valence-2 vertex on the cone and a valence-3 vertex at x,
// and the quad count is the uv area minus one per cell.
#pragma once
#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace rsp::extract {

struct ConeCellRepair {
  int cells_dissolved = 0;
  std::vector<int> removed_vertices;                 // the cones c (no longer used by any face)
  std::vector<std::pair<int, int>> moved_to_cone;    // (y, c): y takes c's position
  std::vector<std::string> problems;                 // cells that could not be dissolved
};

// Is walk w (4 grid vertex ids) a folded cone cell [x, y, c, y] (any rotation)? is_valence1_cone(c)
// decides the cone. Returns the position of c in w, or -1.
int folded_cone_cell_apex(const std::array<int, 4>& w, const std::function<bool(int)>& is_valence1_cone);

// faces: the accepted quads (vertex ids, ccw), without the folded cells; folded: the folded cells,
// apex at w[apex]. movable(y): y may take the cone's place (not a cone or boundary vertex itself).
// The faces need no change (the parallel edges x-y are one vertex pair already); c must be in no
// face, y in one folded cell only, else the cell is listed in problems.
ConeCellRepair dissolve_folded_cone_cells(const std::vector<std::vector<int>>& faces,
                                          const std::vector<std::array<int, 4>>& folded,
                                          const std::function<bool(int)>& is_valence1_cone,
                                          const std::function<bool(int)>& movable);

}  // namespace rsp::extract
