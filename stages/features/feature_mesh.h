// Artifact of the `features` stage: the refined mesh and its constrained (feature + boundary) edges.
// Edge ids are those of core::HalfedgeMesh built from `mesh` (deterministic from the triangles).
#pragma once
#include <vector>

#include "core/mesh.h"

namespace rsp::stages {

struct FeatureMesh {
  core::Mesh mesh;                       // refined: no triangle with two constrained edges, no free
                                         // edge joining two constraint-curve vertices
  std::vector<char> edge_constrained;    // #E: 1 for sharp feature or boundary edges
  std::vector<char> edge_boundary;       // #E: 1 for boundary edges
  std::vector<int> edge_curve;           // #E: feature curve id, -1 for free edges
  std::vector<int> feature_corners;      // vertex ids: curve end points, valence != 2, sharp turns
  int num_curves = 0;
  int num_input_vertices = 0;            // vertices [0, num_input_vertices) are the input's, at
                                         // unchanged positions; later ones were added by splits
};

}  // namespace rsp::stages
