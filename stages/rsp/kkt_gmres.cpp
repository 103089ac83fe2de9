#include "stages/rsp/kkt_gmres.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rsp::stages::rsp_detail {

using Eigen::VectorXd;

GmresResult gmres_solve(const core::SparseMatrix& k, const std::function<VectorXd(const VectorXd&)>& p,
                        const VectorXd& b, VectorXd& x, double tolerance, int max_iterations, int restart) {
  GmresResult res;
  const double bnorm = std::max(b.norm(), 1e-300);
  VectorXd r = b - k * x;
  double rnorm = r.norm();
  res.relative_residual = rnorm / bnorm;
  const int m = std::max(1, restart);
  std::vector<VectorXd> v(m + 1);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(m + 1, m);
  VectorXd cs(m), sn(m), g(m + 1);
  while (res.relative_residual > tolerance && res.iterations < max_iterations) {
    // One cycle of GMRES(m) on k p y = r (right preconditioning: the Arnoldi residual is the true one).
    v[0] = r / rnorm;
    g.setZero();
    g[0] = rnorm;
    h.setZero();
    int j = 0;
    for (; j < m && res.iterations < max_iterations; ++j) {
      VectorXd w = k * p(v[j]);
      ++res.iterations;
      for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
        h(i, j) = w.dot(v[i]);
        w -= h(i, j) * v[i];
      }
      h(j + 1, j) = w.norm();
      v[j + 1] = h(j + 1, j) > 0 ? VectorXd(w / h(j + 1, j)) : VectorXd::Zero(w.size());
      for (int i = 0; i < j; ++i) {  // apply the earlier Givens rotations to the new column
        const double t = cs[i] * h(i, j) + sn[i] * h(i + 1, j);
        h(i + 1, j) = -sn[i] * h(i, j) + cs[i] * h(i + 1, j);
        h(i, j) = t;
      }
      const double d = std::hypot(h(j, j), h(j + 1, j));
      cs[j] = d > 0 ? h(j, j) / d : 1.0;
      sn[j] = d > 0 ? h(j + 1, j) / d : 0.0;
      h(j, j) = d;
      h(j + 1, j) = 0.0;
      g[j + 1] = -sn[j] * g[j];
      g[j] = cs[j] * g[j];
      // Stop the cycle a little below the target: the true residual is checked after the update.
      if (std::abs(g[j + 1]) <= 0.3 * tolerance * bnorm || h(j, j) == 0.0) {
        ++j;
        break;
      }
    }
    // y = R^{-1} g, x += p (V y).
    VectorXd y = VectorXd::Zero(j);
    for (int i = j - 1; i >= 0; --i) {
      double s = g[i];
      for (int l = i + 1; l < j; ++l) s -= h(i, l) * y[l];
      y[i] = h(i, i) != 0.0 ? s / h(i, i) : 0.0;
    }
    VectorXd z = VectorXd::Zero(x.size());
    for (int i = 0; i < j; ++i) z += y[i] * v[i];
    const VectorXd x_new = x + p(z);
    const VectorXd r_new = b - k * x_new;
    const double rnorm_new = r_new.norm();
    if (!(rnorm_new < rnorm)) break;  // stalled (or diverged): keep the best iterate
    x = x_new;
    r = r_new;
    rnorm = rnorm_new;
    res.relative_residual = rnorm / bnorm;
  }
  res.converged = res.relative_residual <= tolerance;
  return res;
}

}  // namespace rsp::stages::rsp_detail
