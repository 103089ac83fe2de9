// The per-edge integrability residual G_e of RSP with corrected signs and edge orientation
// (RSP_MATH 3.2), its analytic Jacobian and the exact Hessian of lambda^T G (RSP_MATH 4).
// Variables x = [u (#V), v (#V), theta (#F)]; v enters through corner values s_c v_i.
//   P_h = 1/2 cot a_k [ (u_j - u_i) - cos2eta (v_j - v_i) - sin2eta (cot a_j (v_k - v_i) + cot a_i (v_k - v_j)) ]
//   interior row:          G_e = P_h0 - P_h1 + theta_f0 - theta_f1 - omega0_e
//   one-sided boundary row: G_e = P_h0                (paper 5.1.3, RSP_MATH 3.3)
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

class IntegrabilitySystem {
 public:
  static constexpr int kJacSlotsPerRow = 12;   // 2 halfedges x (u_i, u_j, v_i, v_j, v_k, theta_f)
  static constexpr int kHessSlotsPerRow = 8;   // 2 halfedges x (theta theta, theta v_i, theta v_j, theta v_k)

  // row_edges: one residual row per listed edge (boundary edges get the one-sided row).
  IntegrabilitySystem(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                      std::vector<int> row_edges);

  int num_rows() const { return static_cast<int>(row_edges_.size()); }
  int num_variables() const { return 2 * nv_ + nf_; }
  const std::vector<int>& row_edges() const { return row_edges_; }

  // G (#rows).
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) const;
  // Jacobian contributions: column jac_column(r, k) (or -1 if unused) gets value vals[12 r + k];
  // several slots of one row may hit the same column (they add up).
  void jacobian_values(const Eigen::VectorXd& x, std::vector<double>& vals) const;
  int jac_column(int r, int k) const { return jac_col_[kJacSlotsPerRow * r + k]; }
  // Residual and Jacobian values in one pass.
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& g, std::vector<double>& jac_vals) const;
  // Hessian of sum_r lambda_r G_r: slot k of row r is the (hess_row, hess_col) entry (hess_row =
  // theta_f); off-diagonal slots stand for both symmetric entries. vals[8 r + k].
  void hessian_values(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda, std::vector<double>& vals) const;
  int hess_row(int r, int k) const { return hess_rc_[2 * (kHessSlotsPerRow * r + k)]; }
  int hess_col(int r, int k) const { return hess_rc_[2 * (kHessSlotsPerRow * r + k) + 1]; }

  // Assembled matrices (tests, diagnostics): J is #rows x n, H = sum lambda_r Hess G_r is n x n.
  Eigen::SparseMatrix<double> jacobian(const Eigen::VectorXd& x) const;
  Eigen::SparseMatrix<double> lagrangian_hessian(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda) const;

 private:
  struct HalfedgeTerm {
    int ui = -1, uj = -1;          // vertex ids of from / to (u columns)
    int vi = -1, vj = -1, vk = -1; // vertex ids of from / to / opposite
    int face = -1;
    double si = 1, sj = 1, sk = 1; // corner signs
    double w = 0, cot_i = 0, cot_j = 0;
    double base = 0;               // phi_f - beta_h (eta = base + theta_f)
  };
  struct HalfedgeEval {
    double p, d_vi, d_vj, d_vk, d_th, d2_thth, d2_thvi, d2_thvj, d2_thvk;
  };
  HalfedgeEval eval_halfedge(const HalfedgeTerm& t, const Eigen::VectorXd& x, bool second) const;

  int nv_ = 0, nf_ = 0;
  std::vector<int> row_edges_;
  std::vector<HalfedgeTerm> terms_;   // 2 per row (second has face = -1 for one-sided rows)
  std::vector<double> omega0_;        // per row
  std::vector<int> jac_col_;
  std::vector<int> hess_rc_;
};

}  // namespace rsp::stages
