#include "core/geometry.h"

#include <cmath>

#include "core/error.h"

namespace rsp::core {

double wrap_angle(double a) {
  const double two_pi = 2.0 * M_PI;
  double r = std::fmod(a + M_PI, two_pi);
  if (r < 0) r += two_pi;
  return r - M_PI;
}

double Geometry::angle_in_face(int f, const Vec3& w) const {
  return std::atan2(w.dot(face_basis_y[f]), w.dot(face_basis_x[f]));
}

Vec3 Geometry::vector_in_face(int f, double a) const {
  return std::cos(a) * face_basis_x[f] + std::sin(a) * face_basis_y[f];
}

Geometry compute_geometry(const Mesh& mesh, const HalfedgeMesh& topo) {
  const int nf = topo.num_faces(), nv = topo.num_vertices(), ne = topo.num_edges();
  const int nh = 3 * nf;
  Geometry g;
  g.halfedge_length.resize(nh);
  g.corner_angle.resize(nh);
  g.corner_cot.resize(nh);
  g.halfedge_cot_weight.resize(nh);
  g.halfedge_angle.resize(nh);
  g.face_area.resize(nf);
  g.vertex_area.assign(nv, 0.0);
  g.face_normal.resize(nf);
  g.face_basis_x.resize(nf);
  g.face_basis_y.resize(nf);
  auto X = [&](int v) { return Vec3(mesh.vertices.row(v).transpose()); };

  for (int f = 0; f < nf; ++f) {
    const Vec3 p[3] = {X(topo.from(3 * f)), X(topo.from(3 * f + 1)), X(topo.from(3 * f + 2))};
    const Vec3 cross = (p[1] - p[0]).cross(p[2] - p[0]);
    const double two_area = cross.norm();
    g.face_area[f] = 0.5 * two_area;
    g.face_normal[f] = two_area > 0 ? Vec3(cross / two_area) : Vec3::UnitZ();
    for (int c = 0; c < 3; ++c) {
      const Vec3 a = p[(c + 1) % 3] - p[c], b = p[(c + 2) % 3] - p[c];
      g.halfedge_length[3 * f + c] = a.norm();
      // Robust angle from atan2(|a x b|, a.b); cot = a.b / |a x b| (two_area is the same for all corners).
      g.corner_angle[3 * f + c] = std::atan2(a.cross(b).norm(), a.dot(b));
      g.corner_cot[3 * f + c] = a.dot(b) / two_area;
    }
    for (int c = 0; c < 3; ++c) g.halfedge_cot_weight[3 * f + c] = 0.5 * g.corner_cot[3 * f + (c + 2) % 3];
    // Halfedge directions in the face basis (RSP_MATH 2): 0, pi - alpha_1, 2 pi - alpha_1 - alpha_2.
    g.halfedge_angle[3 * f] = 0.0;
    g.halfedge_angle[3 * f + 1] = M_PI - g.corner_angle[3 * f + 1];
    g.halfedge_angle[3 * f + 2] = 2.0 * M_PI - g.corner_angle[3 * f + 1] - g.corner_angle[3 * f + 2];
    const Vec3 e0 = p[1] - p[0];
    g.face_basis_x[f] = e0.norm() > 0 ? Vec3(e0.normalized()) : Vec3::UnitX();
    g.face_basis_y[f] = g.face_normal[f].cross(g.face_basis_x[f]);
    for (int c = 0; c < 3; ++c) g.vertex_area[topo.from(3 * f + c)] += g.face_area[f] / 3.0;
    g.total_area += g.face_area[f];
  }

  g.edge_cot_weight.assign(ne, 0.0);
  g.edge_transport.assign(ne, 0.0);
  for (int e = 0; e < ne; ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    g.edge_cot_weight[e] = g.halfedge_cot_weight[h0] + (h1 >= 0 ? g.halfedge_cot_weight[h1] : 0.0);
    // Hinge transport keeps the angle to the shared edge line; the edge direction in f1 is -e_h0
    // (RSP_MATH 2): p1 = p0 - beta_h0 + pi + beta_h1.
    if (h1 >= 0) g.edge_transport[e] = wrap_angle(g.halfedge_angle[h1] - g.halfedge_angle[h0] + M_PI);
  }

  g.angle_defect.assign(nv, 0.0);
  for (int v = 0; v < nv; ++v) {
    if (topo.is_isolated_vertex(v)) continue;
    double sum = 0.0;
    for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c)
      sum += g.corner_angle[*c];
    g.angle_defect[v] = (topo.is_boundary_vertex(v) ? M_PI : 2.0 * M_PI) - sum;
  }
  return g;
}

}  // namespace rsp::core
