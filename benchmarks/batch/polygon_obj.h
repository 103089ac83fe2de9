// Minimal polygon-mesh OBJ reader for peer outputs (quads, maybe some triangles or n-gons):
// "v x y z" and "f a b c ..." with a, a/t, a//n, a/t/n and negative (relative) indices.
#pragma once
#include <string>
#include <vector>

#include "core/mesh.h"

namespace rsp::pipeline::bench {

struct PolygonMesh {
  core::MatX3d vertices;
  std::vector<std::vector<int>> faces;  // 0-based
};

// Throws core::Error(missing_input) if unreadable, Error(bad_input_data) naming the line for a bad
// index or a face with fewer than 3 vertices.
PolygonMesh read_polygon_obj(const std::string& path);

}  // namespace rsp::pipeline::bench
