// The Newton-KKT system of the rsp solve (RSP_MATH 5.2): fixed sparsity pattern of
// [H + delta M, J^T, A^T; J, 0, 0; A, 0, 0], refilled per iteration, plus the residual state.
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <ctime>
#include <utility>
#include <vector>

#include "core/sparse_solver.h"
#include "stages/rsp/rsp_integrability.h"
#include "stages/rsp/rsp_objective.h"
#include "stages/rsp/slot_matrix.h"

namespace rsp::stages::rsp_detail {

using Eigen::VectorXd;

// One linear equality row sum_c a_c x_c = rhs (fixed theta, prescribed values, gauge, pins).
struct LinearRow {
  std::vector<std::pair<int, double>> coeffs;
  double rhs = 0.0;
};

// Process-wide CPU seconds of KKT assembly and residual evaluation (benchmark diagnostics only).
struct KktProblemTimes {
  double assemble_seconds = 0, evaluate_seconds = 0, pattern_seconds = 0;
  int assembles = 0, evaluations = 0;
};
inline KktProblemTimes& kkt_problem_times() {
  static KktProblemTimes times;
  return times;
}
inline double kkt_cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

inline double max_abs(const VectorXd& a) { return a.size() ? a.cwiseAbs().maxCoeff() : 0.0; }

// Residual state of the KKT system at (x, lambda) (RSP_MATH 5.2).
struct State {
  VectorXd x, lambda;            // lambda = [lambda_G; mu_A]
  VectorXd g_res, a_res, grad_phi, grad_l;
  std::vector<double> jac;
  double err = 0, max_res = 0, max_grad = 0, phi = 0;
};

class KktProblem {
 public:
  KktProblem(const IntegrabilitySystem& sys, const RspObjective& obj, const std::vector<LinearRow>& lin,
             const std::vector<double>& prox_diag, const std::vector<double>& mass)
      : sys_(sys), obj_(obj), lin_(lin), n_(sys.num_variables()), mg_(sys.num_rows()),
        ma_(static_cast<int>(lin.size())), kkt_(n_ + mg_ + ma_, n_ + mg_ + ma_), mass_(mass) {
    const double t0 = kkt_cpu_seconds();
    // Fixed pattern of [H + delta M, J^T, A^T; J, 0, 0; A, 0, 0], registered once (RSP_MATH 10).
    for (const auto& [r, c] : obj_.hessian_pattern()) kkt_.add(r, c);
    prox_.assign(prox_diag.begin(), prox_diag.end());
    for (int k = 0; k < n_; ++k) kkt_.add(k, k);
    for (int r = 0; r < mg_; ++r)
      for (int k = 0; k < IntegrabilitySystem::kJacSlotsPerRow; ++k) {
        const int c = sys_.jac_column(r, k);
        if (c < 0) continue;
        kkt_.add(n_ + r, c);
        kkt_.add(c, n_ + r);
      }
    for (int r = 0; r < mg_; ++r)
      for (int k = 0; k < IntegrabilitySystem::kHessSlotsPerRow; ++k) {
        const int a = sys_.hess_row(r, k), b = sys_.hess_col(r, k);
        if (a < 0) continue;
        kkt_.add(a, b);
        if (a != b) kkt_.add(b, a);
      }
    for (int r = 0; r < ma_; ++r)
      for (const auto& [c, v] : lin_[r].coeffs) {
        kkt_.add(n_ + mg_ + r, c);
        kkt_.add(c, n_ + mg_ + r);
      }
    // Explicit (zero) dual diagonal, so the quasi-definite copy -dc I can be set in place.
    for (int r = 0; r < mg_ + ma_; ++r) kkt_.add(n_ + r, n_ + r);
    kkt_.finalize();
    const core::SparseMatrix& m = kkt_.matrix();
    for (int c = n_; c < size(); ++c)
      for (int k = m.outerIndexPtr()[c]; k < m.outerIndexPtr()[c + 1]; ++k)
        if (m.innerIndexPtr()[k] == c) dual_diagonal_.push_back(k);
    kkt_problem_times().pattern_seconds += kkt_cpu_seconds() - t0;
  }

  // The KKT matrix with -dc on the dual diagonal: quasi-definite when H + dx M is positive
  // definite, so LDL^T without pivoting applies (RSP_MATH 5.3, "Faster: LDL^T ...").
  const core::SparseMatrix& regularized(double dc) {
    regularized_ = kkt_.matrix();
    for (int k : dual_diagonal_) regularized_.valuePtr()[k] = -dc;
    return regularized_;
  }

  int size() const { return n_ + mg_ + ma_; }
  int num_variables() const { return n_; }
  int num_residual_rows() const { return mg_; }
  int num_linear_rows() const { return ma_; }

  void evaluate(State& s) const {
    const double t0 = kkt_cpu_seconds();
    evaluate_untimed(s);
    kkt_problem_times().evaluate_seconds += kkt_cpu_seconds() - t0;
    ++kkt_problem_times().evaluations;
  }
  void evaluate_untimed(State& s) const {
    sys_.evaluate(s.x, s.g_res, s.jac);
    s.a_res.resize(ma_);
    for (int r = 0; r < ma_; ++r) {
      double v = -lin_[r].rhs;
      for (const auto& [c, a] : lin_[r].coeffs) v += a * s.x[c];
      s.a_res[r] = v;
    }
    obj_.gradient(s.x, s.grad_phi);
    s.grad_l = s.grad_phi;
    for (int r = 0; r < mg_; ++r) {
      const double l = s.lambda[r];
      if (l == 0.0) continue;
      for (int k = 0; k < IntegrabilitySystem::kJacSlotsPerRow; ++k) {
        const int c = sys_.jac_column(r, k);
        if (c >= 0) s.grad_l[c] += l * s.jac[IntegrabilitySystem::kJacSlotsPerRow * r + k];
      }
    }
    for (int r = 0; r < ma_; ++r)
      for (const auto& [c, a] : lin_[r].coeffs) s.grad_l[c] += a * s.lambda[mg_ + r];
    s.max_res = std::max(max_abs(s.g_res), max_abs(s.a_res));
    s.max_grad = max_abs(s.grad_l);
    s.err = std::sqrt(s.g_res.squaredNorm() + s.a_res.squaredNorm() + s.grad_l.squaredNorm());
    s.phi = obj_.value(s.x);
  }

  // Refills the KKT values at state s (Hessian of the Lagrangian at (x, lambda_G)); `extra` adds
  // extra * diag(A_i, A_i, A_f) to the proximal term (curvature correction of the merit fallback).
  const core::SparseMatrix& assemble(const State& s, double extra = 0.0) {
    const double t0 = kkt_cpu_seconds();
    const core::SparseMatrix& k = assemble_untimed(s, extra);
    kkt_problem_times().assemble_seconds += kkt_cpu_seconds() - t0;
    ++kkt_problem_times().assembles;
    return k;
  }
  const core::SparseMatrix& assemble_untimed(const State& s, double extra) {
    kkt_.set_zero();
    int slot = 0;
    obj_.hessian_values(s.x, hobj_);
    for (double v : hobj_) kkt_.accumulate(slot++, v);
    for (int k = 0; k < n_; ++k) kkt_.accumulate(slot++, prox_[k] + extra * mass_[k]);
    for (int r = 0; r < mg_; ++r)
      for (int k = 0; k < IntegrabilitySystem::kJacSlotsPerRow; ++k) {
        if (sys_.jac_column(r, k) < 0) continue;
        const double v = s.jac[IntegrabilitySystem::kJacSlotsPerRow * r + k];
        kkt_.accumulate(slot++, v);
        kkt_.accumulate(slot++, v);
      }
    sys_.hessian_values(s.x, s.lambda.head(mg_), hg_);
    for (int r = 0; r < mg_; ++r)
      for (int k = 0; k < IntegrabilitySystem::kHessSlotsPerRow; ++k) {
        const int a = sys_.hess_row(r, k), b = sys_.hess_col(r, k);
        if (a < 0) continue;
        const double v = hg_[IntegrabilitySystem::kHessSlotsPerRow * r + k];
        kkt_.accumulate(slot++, v);
        if (a != b) kkt_.accumulate(slot++, v);
      }
    for (int r = 0; r < ma_; ++r)
      for (const auto& [c, a] : lin_[r].coeffs) {
        kkt_.accumulate(slot++, a);
        kkt_.accumulate(slot++, a);
      }
    for (int r = 0; r < mg_ + ma_; ++r) kkt_.accumulate(slot++, 0.0);
    return kkt_.matrix();
  }

  // l1 norm of the constraint residuals (G and A x - b), the penalty of the merit function.
  static double infeasibility(const State& s) { return s.g_res.lpNorm<1>() + s.a_res.lpNorm<1>(); }
  // x-block curvature dx^T (H + proximal) dx of a KKT step d = [dx; dy] from the (unregularized)
  // KKT matrix k: dx^T (k d)_x - dy^T (k d)_y, since (k d)_y = [J; A] dx.
  double curvature(const core::SparseMatrix& k, const VectorXd& d) const {
    const VectorXd kd = k * d;
    return d.head(n_).dot(kd.head(n_)) - d.tail(mg_ + ma_).dot(kd.tail(mg_ + ma_));
  }
  double mass_norm2(const VectorXd& d) const {
    double m = 0;
    for (int k = 0; k < n_; ++k) m += mass_[k] * d[k] * d[k];
    return m;
  }

  VectorXd rhs(const State& s) const {
    VectorXd b(size());
    b << -s.grad_l, -s.g_res, -s.a_res;
    return b;
  }

 private:
  const IntegrabilitySystem& sys_;
  const RspObjective& obj_;
  const std::vector<LinearRow>& lin_;
  int n_, mg_, ma_;
  SlotMatrix kkt_;
  std::vector<double> mass_;  // diag(A_i, A_i, A_f)
  std::vector<double> prox_, hobj_, hg_;
  std::vector<int> dual_diagonal_;  // value indices of the dual diagonal entries
  core::SparseMatrix regularized_;
};

}  // namespace rsp::stages::rsp_detail
