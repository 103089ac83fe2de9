// Loop subdivision of a triangle mesh (Loop 1987): every triangle splits into four, vertex and edge
// points use Loop's masks, so repeated subdivision converges to a C2 (C1 at extraordinary
// vertices) limit surface. Used for convergence studies under refinement (paper 6.3 / Fig. 24).
//   edge point, interior edge (a, b; opposite c, d):  3/8 (a + b) + 1/8 (c + d)
//   edge point, boundary edge:                        1/2 (a + b)
//   even vertex, interior, valence n:  (1 - n beta) v + beta sum neighbours,
//                                      beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n
//   even vertex, boundary:             3/4 v + 1/8 (left + right boundary neighbours)
// Output numbering: the old vertices keep their ids, edge e becomes vertex #V + e (edge ids of
// core::HalfedgeMesh); face f becomes faces 4f .. 4f + 3 (three corner triangles, then the middle
// one), all ccw like f.
#pragma once
#include "core/mesh.h"

namespace rsp::core {

enum class SubdivisionScheme {
  loop,      // Loop's masks (smooth limit surface)
  midpoint,  // 1-to-4 split at edge midpoints, vertices fixed (same surface, finer mesh)
};

// One level. Throws Error(bad_input_data) on a non-manifold mesh (from HalfedgeMesh).
Mesh subdivide(const Mesh& mesh, SubdivisionScheme scheme = SubdivisionScheme::loop);

// `levels` levels (0: a copy).
Mesh subdivide(const Mesh& mesh, int levels, SubdivisionScheme scheme = SubdivisionScheme::loop);

}  // namespace rsp::core
