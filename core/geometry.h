// Intrinsic and extrinsic per-element geometry of a triangle mesh (RSP_MATH.md section 2).
// All arrays indexed by halfedge are also indexed by corner (corner id == outgoing halfedge).
#pragma once
#include <vector>

#include "core/halfedge.h"
#include "core/mesh.h"

namespace rsp::core {

struct Geometry {
  std::vector<double> halfedge_length;  // #H: |x_to - x_from|
  std::vector<double> corner_angle;     // #H: interior angle alpha at corner h (vertex from(h))
  std::vector<double> corner_cot;       // #H: cot(corner_angle)
  std::vector<double> halfedge_cot_weight;  // #H: w_h = 1/2 cot of the angle opposite h
  std::vector<double> edge_cot_weight;  // #E: sum of w_h over the edge's halfedges (cotan Laplacian)
  std::vector<double> halfedge_angle;   // #H: beta_h, ccw angle of h's direction in the face basis
                                        //     (0, pi - alpha_1, 2 pi - alpha_1 - alpha_2)
  std::vector<double> face_area;        // #F
  std::vector<double> vertex_area;      // #V: one third of the incident face areas
  std::vector<Vec3> face_normal;        // #F unit normals
  std::vector<Vec3> face_basis_x;       // #F: b1 = unit(x_1 - x_0)
  std::vector<Vec3> face_basis_y;       // #F: b2 = n x b1
  std::vector<double> edge_transport;   // #E: Levi-Civita transport angle f0 -> f1 across the hinge:
                                        //     an angle p in f0's basis becomes p + edge_transport[e]
                                        //     in f1's basis (0 on boundary edges)
  std::vector<double> angle_defect;     // #V: 2 pi - sum(angles) inside, pi - sum(angles) on the boundary
  double total_area = 0.0;

  // Face-basis angle of a 3D tangent vector w in face f.
  double angle_in_face(int f, const Vec3& w) const;
  // 3D unit tangent vector at angle a in face f's basis.
  Vec3 vector_in_face(int f, double a) const;
};

Geometry compute_geometry(const Mesh& mesh, const HalfedgeMesh& topology);

// Wraps an angle to [-pi, pi).
double wrap_angle(double a);

}  // namespace rsp::core
