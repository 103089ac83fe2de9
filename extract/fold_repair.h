// Fold repair for extraction (design/QUANTIZE_EXTRACT.md section 7, levels 2-3): a fold that
// covers grid points duplicates them (QEx would trace several copies and merge them afterwards).
// Here the copies are merged before extraction instead: each fold region (the faces around the
// negatively oriented uv triangles, grown ring by ring) that is a disk in one chart, without cones
// or feature edges inside, and whose boundary maps to a simple ccw uv polygon, is re-triangulated
// in uv (exact ear clipping of that polygon; interior mesh vertices of the region are dropped).
// Folds at cones (no chart around a cone) or across feature curves: if no such regions exist
// within max_rings, the grown regions may contain cones and feature edges and are split into
// sectors: k >= 2 cut paths of mesh edges from each cone to the region boundary (k sectors of at
// most pi of uv angle each; several start offsets are tried) and the feature edges are kept, and
// each sector is re-triangulated on its own (the cone, the cuts and the features stay as they are).
// Every grid point inside the polygon then exists exactly once, the integer data (cones,
// transitions, feature iso-lines) is unchanged, and the uv area is the same. 3D positions of grid
// points inside a region are projected back onto the region's original triangles.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/halfedge.h"
#include "extract/sanitize.h"
#include "quantize/integer_grid_map.h"

namespace rsp::extract {

struct FoldRepair {
  quantize::IntegerGridMap igm;             // the repaired map (sanitized uvs, vertices compacted)
  int first_new_face = 0;                   // faces >= this are re-triangulated region faces
  std::vector<int> new_face_region;         // per face of igm: region id or -1
  std::vector<std::vector<int>> region_old_faces;  // per region: faces of the input map it replaces
  std::vector<int> new_to_old_vertex;       // vertex of igm -> vertex of the input map
  int num_dropped_vertices = 0;             // interior mesh vertices of the regions
  bool sectors = false;                     // the regions are sectors at cones / along features
  std::string summary;                      // one line
};

// Returns false (with the reason in *why) when some fold region cannot be repaired within
// max_rings rings of growth.
bool repair_fold_regions(const quantize::IntegerGridMap& igm, const core::HalfedgeMesh& topo, const SanitizedMap& map,
                         int max_rings, FoldRepair& out, std::string* why);

// Closest point to p on triangle (a, b, c) in 3D.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector3d& c);

}  // namespace rsp::extract
