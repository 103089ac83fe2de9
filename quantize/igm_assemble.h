// From a (numerically) integer solution to an exact IGM: round the transition translations,
// snap integer-constrained coordinates, and make the corner uvs bitwise consistent with the
// integer transitions ("consistent truncation", QUANTIZE_EXTRACT.md 2.5).
#pragma once
#include <string>
#include <vector>

#include "core/halfedge.h"
#include "quantize/integer_grid_map.h"

namespace rsp::quantize {

struct AssembleStats {
  double max_translation_residual = 0.0;  // max |t - round(t)| over interior edges (both endpoints)
  double max_snap = 0.0;                  // max |x - round(x)| over snapped cone/feature coordinates
  double max_move = 0.0;                  // max change of any corner uv coordinate
};

// corner_uv: #H real uv per corner; edge_rotation: #E. Throws Error(internal) if a translation is
// farther than `tolerance` from an integer or a snapped coordinate farther than `tolerance`.
IntegerGridMap assemble_integer_grid_map(const core::Mesh& mesh, const core::HalfedgeMesh& topo,
                                         const std::vector<Eigen::Vector2d>& corner_uv,
                                         const std::vector<int>& edge_rotation,
                                         const std::vector<char>& edge_feature,
                                         const std::vector<int>& vertex_index_quarters, double tolerance,
                                         AssembleStats* stats = nullptr);

}  // namespace rsp::quantize
