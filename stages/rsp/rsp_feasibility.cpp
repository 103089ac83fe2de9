#include "stages/rsp/rsp_feasibility.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/sparse_solver.h"

namespace rsp::stages::rsp_detail {

namespace {

// r = [G(x); A x - b] and, when c is given, the constraint Jacobian C = [J; A].
void constraint_residual(const IntegrabilitySystem& sys, const std::vector<LinearRow>& lin, const Eigen::VectorXd& x,
                         Eigen::VectorXd& r, core::SparseMatrix* c) {
  const int mg = sys.num_rows(), ma = static_cast<int>(lin.size());
  Eigen::VectorXd g;
  std::vector<double> jac;
  sys.evaluate(x, g, jac);
  r.resize(mg + ma);
  r.head(mg) = g;
  for (int q = 0; q < ma; ++q) {
    double v = -lin[q].rhs;
    for (const auto& [col, a] : lin[q].coeffs) v += a * x[col];
    r[mg + q] = v;
  }
  if (!c) return;
  std::vector<Eigen::Triplet<double>> trips;
  trips.reserve(jac.size() + 2 * ma);
  for (int row = 0; row < mg; ++row)
    for (int k = 0; k < IntegrabilitySystem::kJacSlotsPerRow; ++k) {
      const int col = sys.jac_column(row, k);
      if (col >= 0) trips.emplace_back(row, col, jac[IntegrabilitySystem::kJacSlotsPerRow * row + k]);
    }
  for (int q = 0; q < ma; ++q)
    for (const auto& [col, a] : lin[q].coeffs) trips.emplace_back(mg + q, col, a);
  c->resize(mg + ma, sys.num_variables());
  c->setFromTriplets(trips.begin(), trips.end());
  c->makeCompressed();
}

double max_abs_of(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

FeasibilityResult project_onto_constraints(const IntegrabilitySystem& sys, const std::vector<LinearRow>& lin,
                                           Eigen::VectorXd& x, int max_steps, double tolerance) {
  FeasibilityResult res;
  Eigen::VectorXd r, rt;
  core::SparseMatrix c;
  constraint_residual(sys, lin, x, r, &c);
  res.initial_max = res.final_max = max_abs_of(r);
  if (r.size() == 0) {
    res.reached = true;
    return res;
  }
  core::SparseSolver chol(core::SolverKind::spd);
  bool analyzed = false;
  double mu = 1e-6;
  while (res.steps < max_steps && res.final_max > tolerance) {
    const core::SparseMatrix cct0 = c * c.transpose();
    const double f0 = r.squaredNorm();
    bool accepted = false;
    analyzed = false;  // C's pattern is fixed, but analyze per step in case the product dropped entries
    while (!accepted && mu <= 1e20) {
      core::SparseMatrix m = cct0;
      for (int q = 0; q < m.rows(); ++q) m.coeffRef(q, q) += mu;  // C C^T has a full diagonal: pattern unchanged
      try {
        if (!analyzed) chol.analyze(m), analyzed = true;
        chol.factorize(m);
      } catch (const core::Error&) {
        mu *= 10;
        continue;
      }
      const Eigen::VectorXd dx = -(c.transpose() * chol.solve(r));
      const Eigen::VectorXd xt = x + dx;
      constraint_residual(sys, lin, xt, rt, nullptr);
      if (rt.allFinite() && rt.squaredNorm() < f0) {
        x = xt;
        accepted = true;
        mu = std::max(mu / 10, 1e-14);
      } else {
        mu *= 10;
      }
    }
    if (!accepted) break;
    ++res.steps;
    constraint_residual(sys, lin, x, r, &c);
    res.final_max = max_abs_of(r);
  }
  res.reached = res.final_max <= tolerance;
  return res;
}

}  // namespace rsp::stages::rsp_detail
