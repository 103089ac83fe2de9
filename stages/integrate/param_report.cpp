#include "stages/integrate/param_report.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/exact_predicates.h"

namespace rsp::stages {

std::vector<int> uv_orientations(const Parameterization& param, int nf) {
  std::vector<int> o(nf);
  for (int f = 0; f < nf; ++f)
    o[f] = core::orient2d_sign(param.corner_uv[3 * f], param.corner_uv[3 * f + 1], param.corner_uv[3 * f + 2]);
  return o;
}

ParamReport compute_param_report(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                                 const Parameterization& param, const std::vector<double>& u,
                                 const std::vector<double>& v, const std::vector<double>& theta) {
  const int nf = topo.num_faces();
  RSP_ASSERT(static_cast<int>(param.corner_uv.size()) == 3 * nf, "corner_uv size");
  ParamReport r;
  r.num_faces = nf;
  r.edge_vector_error = param.edge_vector_error;
  r.seam_residual = param.seam_residual;
  r.alignment_residual = param.alignment_residual;
  r.uv_extent = param.uv_extent;
  const std::vector<int> orient = uv_orientations(param, nf);
  double uv_area_total = 0, area_total = 0;
  for (int f = 0; f < nf; ++f) {
    if (orient[f] < 0) ++r.flipped_triangles;
    if (orient[f] == 0) ++r.degenerate_triangles;
    const Eigen::Vector2d e1 = param.corner_uv[3 * f + 1] - param.corner_uv[3 * f];
    const Eigen::Vector2d e2 = param.corner_uv[3 * f + 2] - param.corner_uv[3 * f];
    uv_area_total += 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
    area_total += geom.face_area[f];
  }
  const double log_global = (uv_area_total > 0 && area_total > 0) ? std::log(uv_area_total / area_total) : 0.0;
  double wsum = 0, no2 = 0, no1 = 0, ie2 = 0, ad2 = 0, sd2 = 0, st2 = 0, ar2 = 0;
  for (int f = 0; f < nf; ++f) {
    if (orient[f] <= 0) continue;
    // Face-basis coordinates of the corners: x0 = 0, x1 on b1, x2 at angle alpha_0.
    const double l01 = geom.halfedge_length[3 * f], l20 = geom.halfedge_length[3 * f + 2];
    const double a0 = geom.corner_angle[3 * f];
    Eigen::Matrix2d e;
    e << l01, l20 * std::cos(a0), 0.0, l20 * std::sin(a0);
    Eigen::Matrix2d uvm;
    uvm.col(0) = param.corner_uv[3 * f + 1] - param.corner_uv[3 * f];
    uvm.col(1) = param.corner_uv[3 * f + 2] - param.corner_uv[3 * f];
    const Eigen::Matrix2d jac = uvm * e.inverse();  // face basis -> uv
    const Eigen::Matrix2d y = jac.inverse();        // columns: 3D images of the u and v axes
    const Eigen::Vector2d y1 = y.col(0), y2 = y.col(1);
    const double area = geom.face_area[f];
    const double cosang = std::clamp(y1.dot(y2) / (y1.norm() * y2.norm()), -1.0, 1.0);
    const double nonorth = std::abs(std::acos(cosang) * 180.0 / M_PI - 90.0);
    const double psi = field.face_angle[f] + theta[f];
    const Eigen::Vector2d x1(std::cos(psi), std::sin(psi)), x2(-std::sin(psi), std::cos(psi));
    double uf = 0, vf = 0;
    for (int c = 0; c < 3; ++c) {
      const int h = 3 * f + c, vid = topo.from(h);
      uf += u[vid] / 3.0;
      vf += field.corner_sign[h] * v[vid] / 3.0;
    }
    const double ie = std::sqrt((std::exp(uf + vf) * y1 - x1).squaredNorm() + (std::exp(uf - vf) * y2 - x2).squaredNorm());
    const double rot = std::atan2(y(1, 0) - y(0, 1), y(0, 0) + y(1, 1));  // closest rotation (2D polar)
    const double ad = std::abs(core::wrap_angle(rot - psi)) * 180.0 / M_PI;
    const double u_est = -0.5 * (std::log(y1.norm()) + std::log(y2.norm()));
    const double v_est = -0.5 * (std::log(y1.norm()) - std::log(y2.norm()));
    const double uv_area = 0.5 * std::abs(uvm.determinant());
    const double ar = std::log(uv_area / area) - log_global;
    wsum += area;
    no2 += area * nonorth * nonorth;
    no1 += area * nonorth;
    r.nonorthogonality_max_deg = std::max(r.nonorthogonality_max_deg, nonorth);
    ie2 += area * ie * ie;
    ad2 += area * ad * ad;
    sd2 += area * (uf - u_est) * (uf - u_est);
    st2 += area * (vf - v_est) * (vf - v_est);
    ar2 += area * ar * ar;
  }
  if (wsum > 0) {
    r.nonorthogonality_l2_deg = std::sqrt(no2 / wsum);
    r.nonorthogonality_mean_deg = no1 / wsum;
    r.integration_error_l2 = std::sqrt(ie2 / wsum);
    r.angle_deviation_l2_deg = std::sqrt(ad2 / wsum);
    r.scale_deviation_l2 = std::sqrt(sd2 / wsum);
    r.stretch_deviation_l2 = std::sqrt(st2 / wsum);
    r.area_distortion_l2 = std::sqrt(ar2 / wsum);
  }
  return r;
}

}  // namespace rsp::stages
