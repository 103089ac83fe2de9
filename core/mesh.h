// Indexed triangle mesh: the artifact of `load` and the input of every numeric structure.
// Conventions (design/ARCHITECTURE.md, RSP_MATH.md section 2): triangles are counter-clockwise
// about the outward normal; halfedge h = 3f + c runs from corner c to corner c+1.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rsp::core {

using Vec3 = Eigen::Vector3d;
using MatX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // #V by 3 positions
using MatX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;     // #F by 3 vertex ids

struct Mesh {
  MatX3d vertices;   // #V by 3
  MatX3i triangles;  // #F by 3, ccw about the outward normal

  int num_vertices() const { return static_cast<int>(vertices.rows()); }
  int num_faces() const { return static_cast<int>(triangles.rows()); }
};

// Similarity transform from the user's units to the normalized mesh (total area 1):
// x_normalized = scale * (x_user - translation).
struct NormalizeTransform {
  Vec3 translation = Vec3::Zero();
  double scale = 1.0;

  Vec3 to_user(const Vec3& x) const { return x / scale + translation; }
  Vec3 to_normalized(const Vec3& x) const { return scale * (x - translation); }
  double length_to_user(double l) const { return l / scale; }
};

// Sum of the triangle areas.
double surface_area(const Mesh& mesh);

// Translates to the area-weighted centroid and scales to total area 1.
NormalizeTransform normalize_area(Mesh& mesh);

}  // namespace rsp::core
