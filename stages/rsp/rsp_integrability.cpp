#include "stages/rsp/rsp_integrability.h"

#include <cmath>

#include "core/error.h"

namespace rsp::stages {

IntegrabilitySystem::IntegrabilitySystem(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                         const FrameField& field, std::vector<int> row_edges)
    : nv_(topo.num_vertices()), nf_(topo.num_faces()), row_edges_(std::move(row_edges)) {
  RSP_ASSERT(static_cast<int>(field.face_angle.size()) == nf_, "frame field has " << field.face_angle.size()
                                                                                   << " face angles for " << nf_ << " faces");
  RSP_ASSERT(static_cast<int>(field.corner_sign.size()) == 3 * nf_, "frame field corner signs: " << field.corner_sign.size());
  RSP_ASSERT(static_cast<int>(field.edge_omega0.size()) == topo.num_edges(), "frame field omega0 size");
  const int m = num_rows();
  terms_.resize(2 * m);
  omega0_.resize(m);
  jac_col_.assign(kJacSlotsPerRow * m, -1);
  hess_rc_.assign(2 * kHessSlotsPerRow * m, -1);
  const int n_u = 0, n_v = nv_, n_t = 2 * nv_;
  for (int r = 0; r < m; ++r) {
    const int e = row_edges_[r];
    const int hs[2] = {topo.edge_h0(e), topo.edge_h1(e)};
    omega0_[r] = hs[1] >= 0 ? field.edge_omega0[e] : 0.0;
    for (int s = 0; s < 2; ++s) {
      const int h = hs[s];
      if (h < 0) continue;
      HalfedgeTerm& t = terms_[2 * r + s];
      const int hn = core::HalfedgeMesh::next(h), hp = core::HalfedgeMesh::prev(h);
      t.ui = t.vi = topo.from(h);
      t.uj = t.vj = topo.to(h);
      t.vk = topo.opposite_vertex(h);
      t.face = core::HalfedgeMesh::face(h);
      t.si = field.corner_sign[h];
      t.sj = field.corner_sign[hn];
      t.sk = field.corner_sign[hp];
      t.w = geom.halfedge_cot_weight[h];
      t.cot_i = geom.corner_cot[h];
      t.cot_j = geom.corner_cot[hn];
      t.base = field.face_angle[t.face] - geom.halfedge_angle[h];
      int* jc = &jac_col_[kJacSlotsPerRow * r + 6 * s];
      jc[0] = n_u + t.ui;
      jc[1] = n_u + t.uj;
      jc[2] = n_v + t.vi;
      jc[3] = n_v + t.vj;
      jc[4] = n_v + t.vk;
      jc[5] = n_t + t.face;
      int* hc = &hess_rc_[2 * (kHessSlotsPerRow * r + 4 * s)];
      const int th = n_t + t.face;
      hc[0] = th, hc[1] = th;
      hc[2] = th, hc[3] = n_v + t.vi;
      hc[4] = th, hc[5] = n_v + t.vj;
      hc[6] = th, hc[7] = n_v + t.vk;
    }
  }
}

IntegrabilitySystem::HalfedgeEval IntegrabilitySystem::eval_halfedge(const HalfedgeTerm& t, const Eigen::VectorXd& x,
                                                                     bool second) const {
  // RSP_MATH 3.2 and the derivative table of RSP_MATH 4 (corner values V = s v).
  const double Vi = t.si * x[nv_ + t.vi], Vj = t.sj * x[nv_ + t.vj], Vk = t.sk * x[nv_ + t.vk];
  const double eta2 = 2.0 * (t.base + x[2 * nv_ + t.face]);
  const double c = std::cos(eta2), s = std::sin(eta2);
  const double Y = Vj - Vi;
  const double Z = t.cot_j * (Vk - Vi) + t.cot_i * (Vk - Vj);
  const double w = t.w;
  HalfedgeEval ev;
  ev.p = w * ((x[t.uj] - x[t.ui]) - c * Y - s * Z);
  ev.d_vi = w * (c + s * t.cot_j);
  ev.d_vj = w * (-c + s * t.cot_i);
  ev.d_vk = -w * s * (t.cot_i + t.cot_j);
  ev.d_th = 2.0 * w * (s * Y - c * Z);
  if (second) {
    ev.d2_thth = 4.0 * w * (c * Y + s * Z);
    ev.d2_thvi = 2.0 * w * (-s + c * t.cot_j);
    ev.d2_thvj = 2.0 * w * (s + c * t.cot_i);
    ev.d2_thvk = -2.0 * w * c * (t.cot_i + t.cot_j);
  } else {
    ev.d2_thth = ev.d2_thvi = ev.d2_thvj = ev.d2_thvk = 0.0;
  }
  return ev;
}

void IntegrabilitySystem::residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  const int m = num_rows();
  g.resize(m);
  for (int r = 0; r < m; ++r) {
    const HalfedgeTerm& t0 = terms_[2 * r];
    const HalfedgeTerm& t1 = terms_[2 * r + 1];
    double val = eval_halfedge(t0, x, false).p;
    if (t1.face >= 0)
      val += -eval_halfedge(t1, x, false).p + x[2 * nv_ + t0.face] - x[2 * nv_ + t1.face] - omega0_[r];
    g[r] = val;
  }
}

void IntegrabilitySystem::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& g, std::vector<double>& vals) const {
  const int m = num_rows();
  g.resize(m);
  vals.assign(static_cast<size_t>(kJacSlotsPerRow) * m, 0.0);
  for (int r = 0; r < m; ++r) {
    double val = 0.0;
    for (int s = 0; s < 2; ++s) {
      const HalfedgeTerm& t = terms_[2 * r + s];
      if (t.face < 0) continue;
      const double sg = s == 0 ? 1.0 : -1.0;  // orientation sign (RSP_MATH 3.2)
      const HalfedgeEval ev = eval_halfedge(t, x, false);
      val += sg * ev.p;
      double* jv = &vals[kJacSlotsPerRow * r + 6 * s];
      jv[0] = -sg * t.w;
      jv[1] = sg * t.w;
      jv[2] = sg * t.si * ev.d_vi;
      jv[3] = sg * t.sj * ev.d_vj;
      jv[4] = sg * t.sk * ev.d_vk;
      jv[5] = sg * ev.d_th;
    }
    const HalfedgeTerm& t1 = terms_[2 * r + 1];
    if (t1.face >= 0) {
      const int f0 = terms_[2 * r].face;
      val += x[2 * nv_ + f0] - x[2 * nv_ + t1.face] - omega0_[r];
      vals[kJacSlotsPerRow * r + 5] += 1.0;
      vals[kJacSlotsPerRow * r + 11] -= 1.0;
    }
    g[r] = val;
  }
}

void IntegrabilitySystem::jacobian_values(const Eigen::VectorXd& x, std::vector<double>& vals) const {
  Eigen::VectorXd g;
  evaluate(x, g, vals);
}

void IntegrabilitySystem::hessian_values(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda,
                                         std::vector<double>& vals) const {
  const int m = num_rows();
  vals.assign(static_cast<size_t>(kHessSlotsPerRow) * m, 0.0);
  for (int r = 0; r < m; ++r) {
    for (int s = 0; s < 2; ++s) {
      const HalfedgeTerm& t = terms_[2 * r + s];
      if (t.face < 0) continue;
      const double f = (s == 0 ? 1.0 : -1.0) * lambda[r];
      const HalfedgeEval ev = eval_halfedge(t, x, true);
      double* hv = &vals[kHessSlotsPerRow * r + 4 * s];
      hv[0] = f * ev.d2_thth;
      hv[1] = f * t.si * ev.d2_thvi;
      hv[2] = f * t.sj * ev.d2_thvj;
      hv[3] = f * t.sk * ev.d2_thvk;
    }
  }
}

Eigen::SparseMatrix<double> IntegrabilitySystem::jacobian(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g;
  std::vector<double> vals;
  evaluate(x, g, vals);
  std::vector<Eigen::Triplet<double>> trips;
  for (int r = 0; r < num_rows(); ++r)
    for (int k = 0; k < kJacSlotsPerRow; ++k)
      if (jac_column(r, k) >= 0) trips.emplace_back(r, jac_column(r, k), vals[kJacSlotsPerRow * r + k]);
  Eigen::SparseMatrix<double> j(num_rows(), num_variables());
  j.setFromTriplets(trips.begin(), trips.end());
  return j;
}

Eigen::SparseMatrix<double> IntegrabilitySystem::lagrangian_hessian(const Eigen::VectorXd& x,
                                                                    const Eigen::VectorXd& lambda) const {
  std::vector<double> vals;
  hessian_values(x, lambda, vals);
  std::vector<Eigen::Triplet<double>> trips;
  for (int r = 0; r < num_rows(); ++r)
    for (int k = 0; k < kHessSlotsPerRow; ++k) {
      const int a = hess_row(r, k), b = hess_col(r, k);
      if (a < 0) continue;
      const double v = vals[kHessSlotsPerRow * r + k];
      trips.emplace_back(a, b, v);
      if (a != b) trips.emplace_back(b, a, v);
    }
  Eigen::SparseMatrix<double> h(num_variables(), num_variables());
  h.setFromTriplets(trips.begin(), trips.end());
  return h;
}

}  // namespace rsp::stages
