#include "core/mesh.h"

#include <cmath>

#include "core/error.h"

namespace rsp::core {

double surface_area(const Mesh& mesh) {
  double area = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 a = mesh.vertices.row(mesh.triangles(f, 0)).transpose();
    const Vec3 b = mesh.vertices.row(mesh.triangles(f, 1)).transpose();
    const Vec3 c = mesh.vertices.row(mesh.triangles(f, 2)).transpose();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

NormalizeTransform normalize_area(Mesh& mesh) {
  NormalizeTransform t;
  double area = 0.0;
  Vec3 centroid = Vec3::Zero();
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 a = mesh.vertices.row(mesh.triangles(f, 0)).transpose();
    const Vec3 b = mesh.vertices.row(mesh.triangles(f, 1)).transpose();
    const Vec3 c = mesh.vertices.row(mesh.triangles(f, 2)).transpose();
    const double af = 0.5 * (b - a).cross(c - a).norm();
    area += af;
    centroid += af * (a + b + c) / 3.0;
  }
  if (!(area > 0.0) || !std::isfinite(area))
    throw Error(ErrorCode::bad_input_data, "mesh has zero or non-finite total area");
  t.translation = centroid / area;
  t.scale = 1.0 / std::sqrt(area);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    mesh.vertices.row(v) = t.to_normalized(mesh.vertices.row(v).transpose()).transpose();
  return t;
}

}  // namespace rsp::core
