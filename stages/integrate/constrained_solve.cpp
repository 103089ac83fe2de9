#include "stages/integrate/constrained_solve.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace rsp::stages {

using core::Error;
using core::ErrorCode;

namespace {

double max_abs(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

Eigen::VectorXd solve_kkt(const core::SparseMatrix& m, const Eigen::VectorXd& b, const core::SparseMatrix& d,
                          const Eigen::VectorXd& e, ConstrainedSolveStats& st) {
  const int n = static_cast<int>(m.rows()), nd = static_cast<int>(d.rows());
  double diag = 0;
  for (int k = 0; k < n; ++k) diag += std::abs(m.coeff(k, k));
  const double delta = 1e-9 * diag / std::max(1, n);  // keeps dependent (consistent) rows solvable
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(m.nonZeros() + 2 * d.nonZeros() + nd);
  for (int k = 0; k < m.outerSize(); ++k)
    for (core::SparseMatrix::InnerIterator it(m, k); it; ++it) trip.emplace_back(it.row(), it.col(), it.value());
  for (int k = 0; k < d.outerSize(); ++k)
    for (core::SparseMatrix::InnerIterator it(d, k); it; ++it) {
      trip.emplace_back(n + it.row(), it.col(), it.value());
      trip.emplace_back(it.col(), n + it.row(), it.value());
    }
  for (int r = 0; r < nd; ++r) trip.emplace_back(n + r, n + r, -delta);
  core::SparseMatrix kkt(n + nd, n + nd);
  kkt.setFromTriplets(trip.begin(), trip.end());
  kkt.makeCompressed();
  Eigen::VectorXd rhs(n + nd);
  rhs << b, e;
  core::SparseSolver solver(core::SolverKind::general);
  solver.compute(kkt);
  Eigen::VectorXd z = solver.solve(rhs);
  for (int it = 0; it < 10; ++it) {
    Eigen::VectorXd res = rhs - kkt * z;
    res.tail(nd) -= delta * z.tail(nd);  // residual of the unregularized KKT
    st.constraint_residual = max_abs(res.tail(nd));
    if (it >= 1 && st.constraint_residual <= 1e-15 * std::max(1.0, max_abs(z.head(n)))) break;
    z += solver.solve(res);
    ++st.refinement_steps;
  }
  st.used_kkt = true;
  return z.head(n);
}

}  // namespace

static Eigen::VectorXd solve_constrained_impl(const core::SparseMatrix& m, const Eigen::VectorXd& b,
                                       const core::SparseMatrix& d, const Eigen::VectorXd& e,
                                       ConstrainedSolveStats& st, int schur_max_rows);

Eigen::VectorXd solve_constrained_spd(const core::SparseMatrix& m, const Eigen::VectorXd& b,
                                      const core::SparseMatrix& d, const Eigen::VectorXd& e,
                                      ConstrainedSolveStats* stats, int schur_max_rows) {
  ConstrainedSolveStats local;
  ConstrainedSolveStats& st = stats ? *stats : local;
  st = ConstrainedSolveStats{};
  const int n = static_cast<int>(m.rows()), nd = static_cast<int>(d.rows());
  RSP_ASSERT(m.cols() == n && b.size() == n && d.cols() == n && e.size() == nd, "solve_constrained_spd: sizes");
  if (n == 0) return Eigen::VectorXd();
  if (nd > 0) {
    // Augmented Lagrangian form: M + rho D^T D, b + rho D^T e has the same constrained minimizer and
    // is SPD when M is SPD on null(D) only (deferred gauge rows, translations seen by no energy term).
    double diag = 0;
    for (int k = 0; k < n; ++k) diag += std::abs(m.coeff(k, k));
    const double rho = diag / n;
    const core::SparseMatrix dt = d.transpose();
    const core::SparseMatrix m_aug = m + rho * core::SparseMatrix(dt * d);
    const Eigen::VectorXd b_aug = b + rho * (dt * e);
    return solve_constrained_impl(m_aug, b_aug, d, e, st, schur_max_rows);
  }
  return solve_constrained_impl(m, b, d, e, st, schur_max_rows);
}

static Eigen::VectorXd solve_constrained_impl(const core::SparseMatrix& m, const Eigen::VectorXd& b,
                                       const core::SparseMatrix& d, const Eigen::VectorXd& e,
                                       ConstrainedSolveStats& st, int schur_max_rows) {
  const int nd = static_cast<int>(d.rows());
  Eigen::VectorXd y;
  if (nd > schur_max_rows) {
    y = solve_kkt(m, b, d, e, st);
  } else {
    core::SparseSolver solver(core::SolverKind::spd);
    solver.compute(m);
    y = solver.solve(b);
    if (nd == 0) {
      y += solver.solve(Eigen::VectorXd(b - m * y));  // one refinement step against round-off
      st.refinement_steps = 1;
      return y;
    }
    const core::SparseMatrix dt = d.transpose();
    const Eigen::MatrixXd z = solver.solve(Eigen::MatrixXd(dt));  // M^-1 D^T, n x nd
    const Eigen::MatrixXd s = Eigen::MatrixXd(d * z);              // D M^-1 D^T
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(s);
    Eigen::VectorXd lambda = cod.solve(Eigen::VectorXd(d * y - e));
    y -= z * lambda;
    // Refinement on the KKT residual (r1, r2) = (b - M y - D^T lambda, e - D y).
    for (int it = 0; it < 6; ++it) {
      const Eigen::VectorXd r2 = e - d * y;
      const Eigen::VectorXd r1 = b - m * y - dt * lambda;
      st.constraint_residual = max_abs(r2);
      if (it >= 1 && st.constraint_residual <= 1e-15 * std::max(1.0, max_abs(y))) break;
      const Eigen::VectorXd dy0 = solver.solve(r1);
      const Eigen::VectorXd dl = cod.solve(Eigen::VectorXd(d * dy0 - r2));
      y += dy0 - z * dl;
      lambda += dl;
      ++st.refinement_steps;
    }
  }
  st.constraint_residual = max_abs(e - d * y);
  const double scale = std::max(1.0, max_abs(y));
  if (st.constraint_residual > 1e-9 * scale)
    throw Error(ErrorCode::stage_failed, "integrate: constraints cannot be met (residual " +
                                             std::to_string(st.constraint_residual) +
                                             " after refinement): inconsistent seam / alignment rows");
  return y;
}

}  // namespace rsp::stages
