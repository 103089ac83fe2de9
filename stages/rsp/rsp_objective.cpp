#include "stages/rsp/rsp_objective.h"

#include <cmath>

#include "core/error.h"

namespace rsp::stages {

RspObjective::RspObjective(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                           const RspOptions& options, const RspTargets& targets)
    : nv_(topo.num_vertices()), nf_(topo.num_faces()), opt_(options) {
  vertex_area_ = geom.vertex_area;
  face_area_ = geom.face_area;
  const double w = opt_.distortion_weight;
  // Phi_dist = D * 2[(1-w) sum A u^2 + w sum A v^2] (RSP_MATH 5.1; w = 0.5 gives Phi_iso).
  cu_ = opt_.distortion * 4.0 * (1.0 - w);
  cv_ = opt_.distortion * 4.0 * w;
  // Phi_align = a sum A_f theta^2; Phi_curv = c (sum A_f theta^2 + sum A_i (v - v0)^2) (paper 6.4.2).
  ct_ = 2.0 * (opt_.alignment + opt_.curvature);
  cv0_ = 2.0 * opt_.curvature;
  if (opt_.curvature > 0) {
    if (static_cast<int>(targets.aspect.size()) != nv_)
      throw core::Error(core::ErrorCode::bad_config, "rsp: curvature objective needs an aspect target per vertex (got " +
                                                         std::to_string(targets.aspect.size()) + " values for " +
                                                         std::to_string(nv_) + " vertices)");
    aspect_ = targets.aspect;
  }
  // Signed corner Laplacian: sum_f sum_h w_h (s_j v_j - s_i v_i)^2 = v^T L_s v.
  if (opt_.regularizer != 0.0) {
    for (int h = 0; h < topo.num_halfedges(); ++h) {
      const int i = topo.from(h), j = topo.to(h);
      const double si = field.corner_sign[h], sj = field.corner_sign[core::HalfedgeMesh::next(h)];
      const double wh = geom.halfedge_cot_weight[h];
      ls_rc_.push_back({i, i}), ls_val_.push_back(wh);
      ls_rc_.push_back({j, j}), ls_val_.push_back(wh);
      ls_rc_.push_back({i, j}), ls_val_.push_back(-wh * si * sj);
      ls_rc_.push_back({j, i}), ls_val_.push_back(-wh * si * sj);
    }
  }
  if (opt_.chebyshev != 0.0) {
    faces_.resize(nf_);
    for (int f = 0; f < nf_; ++f) {
      for (int c = 0; c < 3; ++c) {
        faces_[f].vtx[c] = topo.from(3 * f + c);
        faces_[f].sign[c] = field.corner_sign[3 * f + c];
      }
      faces_[f].area = geom.face_area[f];
    }
  }
  // Pattern: diagonal of all variables, L_s entries on (v, v), Chebyshev 6x6 blocks.
  for (int k = 0; k < 2 * nv_ + nf_; ++k) pattern_.push_back({k, k});
  for (const auto& [a, b] : ls_rc_) pattern_.push_back({nv_ + a, nv_ + b});
  for (const Face& f : faces_)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        pattern_.push_back({f.vtx[a], f.vtx[b]});
        pattern_.push_back({f.vtx[a], nv_ + f.vtx[b]});
        pattern_.push_back({nv_ + f.vtx[a], f.vtx[b]});
        pattern_.push_back({nv_ + f.vtx[a], nv_ + f.vtx[b]});
      }
}

void RspObjective::chebyshev_terms(const Face& f, const Eigen::VectorXd& x, double& r, double& dr_dv,
                                   double& d2r_dv2) const {
  // r = -2 u_mean + log(e^{2 v_mean} + e^{-2 v_mean}) (RSP_MATH 5.1), v_mean of signed corner values.
  double um = 0, vm = 0;
  for (int c = 0; c < 3; ++c) {
    um += x[f.vtx[c]] / 3.0;
    vm += f.sign[c] * x[nv_ + f.vtx[c]] / 3.0;
  }
  const double a = std::abs(2.0 * vm);
  r = -2.0 * um + a + std::log1p(std::exp(-2.0 * a));
  const double th = std::tanh(2.0 * vm);
  dr_dv = 2.0 * th;
  d2r_dv2 = 4.0 * (1.0 - th * th);
}

double RspObjective::value(const Eigen::VectorXd& x) const {
  double phi = 0.0;
  for (int i = 0; i < nv_; ++i) {
    const double u = x[i], v = x[nv_ + i], A = vertex_area_[i];
    phi += 0.5 * A * (cu_ * u * u + cv_ * v * v);
    if (cv0_ != 0) phi += 0.5 * cv0_ * A * (v - aspect_[i]) * (v - aspect_[i]);
  }
  for (int f = 0; f < nf_; ++f) phi += 0.5 * ct_ * face_area_[f] * x[2 * nv_ + f] * x[2 * nv_ + f];
  for (size_t k = 0; k < ls_rc_.size(); ++k)
    phi += opt_.regularizer * ls_val_[k] * x[nv_ + ls_rc_[k].first] * x[nv_ + ls_rc_[k].second];
  for (const Face& f : faces_) {
    double r, d, d2;
    chebyshev_terms(f, x, r, d, d2);
    phi += opt_.chebyshev * f.area * r * r;
  }
  return phi;
}

void RspObjective::gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  g.setZero(2 * nv_ + nf_);
  for (int i = 0; i < nv_; ++i) {
    const double A = vertex_area_[i];
    g[i] = cu_ * A * x[i];
    g[nv_ + i] = cv_ * A * x[nv_ + i];
    if (cv0_ != 0) g[nv_ + i] += cv0_ * A * (x[nv_ + i] - aspect_[i]);
  }
  for (int f = 0; f < nf_; ++f) g[2 * nv_ + f] = ct_ * face_area_[f] * x[2 * nv_ + f];
  for (size_t k = 0; k < ls_rc_.size(); ++k)
    g[nv_ + ls_rc_[k].first] += 2.0 * opt_.regularizer * ls_val_[k] * x[nv_ + ls_rc_[k].second];
  for (const Face& f : faces_) {
    double r, d, d2;
    chebyshev_terms(f, x, r, d, d2);
    const double s = 2.0 * opt_.chebyshev * f.area * r;
    for (int c = 0; c < 3; ++c) {
      g[f.vtx[c]] += s * (-2.0 / 3.0);
      g[nv_ + f.vtx[c]] += s * d * f.sign[c] / 3.0;
    }
  }
}

void RspObjective::hessian_values(const Eigen::VectorXd& x, std::vector<double>& vals) const {
  vals.clear();
  vals.reserve(pattern_.size());
  for (int i = 0; i < nv_; ++i) vals.push_back(cu_ * vertex_area_[i]);
  for (int i = 0; i < nv_; ++i) vals.push_back((cv_ + cv0_) * vertex_area_[i]);
  for (int f = 0; f < nf_; ++f) vals.push_back(ct_ * face_area_[f]);
  for (double l : ls_val_) vals.push_back(2.0 * opt_.regularizer * l);
  for (const Face& f : faces_) {
    // H = 2 A (grad r grad r^T + r Hess r) (the code's full second-order form, RSP_MATH 5.1).
    double r, d, d2;
    chebyshev_terms(f, x, r, d, d2);
    const double k = 2.0 * opt_.chebyshev * f.area;
    double gu[3], gv[3];
    for (int c = 0; c < 3; ++c) {
      gu[c] = -2.0 / 3.0;
      gv[c] = d * f.sign[c] / 3.0;
    }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        vals.push_back(k * gu[a] * gu[b]);
        vals.push_back(k * gu[a] * gv[b]);
        vals.push_back(k * gv[a] * gu[b]);
        vals.push_back(k * (gv[a] * gv[b] + r * d2 * f.sign[a] * f.sign[b] / 9.0));
      }
  }
}

bool RspObjective::depends_on_constant_u() const { return cu_ != 0.0 || opt_.chebyshev != 0.0; }

}  // namespace rsp::stages
