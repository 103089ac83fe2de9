// Phase accounting of the rsp KKT Schur path (issue 3, the speed benchmark's --phases): the
// symbolic analysis and the pattern of S run once per KktSolver, later factorizations only refill
// values, and each step still solves the KKT system (checked against the LDL^T path).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "core/sparse_solver.h"
#include "stages/rsp/rsp_kkt_problem.h"
#include "stages/rsp/rsp_kkt_solver.h"
#include "stages/rsp/rsp_solver.h"
#include "tests/stages/rsp_cube_case.h"

namespace rsp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using stages::rsp_detail::KktMethod;
using stages::rsp_detail::KktSolver;

// The real rsp KKT system of the spherified cube: the Schur path's steps solve it to 1e-10, agree
// with the LDL^T path, and the symbolic analysis runs once (later factorizations only refill).
TEST(KktSchurPhases, SymbolicAnalysisOnceAndStepsMatchTheLdltPath) {
  const testing::CubeCase c = testing::make_cube(5);
  stages::RspOptions options;
  const stages::IntegrabilitySystem sys(c.topo, c.geom, c.field,
                                        stages::rsp_residual_edges(c.topo, {}, options.boundary_mode));
  const stages::RspObjective obj(c.topo, c.geom, c.field, options, stages::RspTargets{});
  const std::vector<stages::rsp_detail::LinearRow> lin = {{{{0, 1.0}}, 0.0}};
  const int nv = c.topo.num_vertices(), nf = c.topo.num_faces();
  std::vector<double> prox(2 * nv + nf), mass(2 * nv + nf);
  for (int i = 0; i < nv; ++i)
    prox[i] = prox[nv + i] = options.proximal * c.geom.vertex_area[i], mass[i] = mass[nv + i] = c.geom.vertex_area[i];
  for (int f = 0; f < nf; ++f) prox[2 * nv + f] = options.proximal * c.geom.face_area[f], mass[2 * nv + f] = c.geom.face_area[f];
  stages::rsp_detail::KktProblem kkt(sys, obj, lin, prox, mass);
  KktSolver schur(KktMethod::schur), ldlt(KktMethod::ldlt);
  auto& tot = stages::rsp_detail::kkt_solver_totals();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 3; ++trial) {
    stages::rsp_detail::State st;
    st.x = VectorXd::Zero(kkt.num_variables());
    st.lambda = VectorXd::Zero(kkt.num_residual_rows() + kkt.num_linear_rows());
    for (int i = 0; trial > 0 && i < st.x.size(); ++i) st.x[i] = u(rng);
    for (int i = 0; trial > 0 && i < st.lambda.size(); ++i) st.lambda[i] = 1e-3 * u(rng);
    kkt.evaluate(st);
    const core::SparseMatrix& k = kkt.assemble(st);
    const VectorXd b = kkt.rhs(st);
    const stages::rsp_detail::KktSolverTotals before = tot;
    const VectorXd d = schur.solve(kkt, k, b, "test");
    const stages::rsp_detail::KktSolverTotals after = tot;
    const VectorXd d_ref = ldlt.solve(kkt, k, b, "test");
    EXPECT_LT((k * d - b).norm() / b.norm(), 1e-10) << "trial " << trial;
    EXPECT_LT((k * d_ref - b).norm() / b.norm(), 1e-10) << "trial " << trial;
    // At the zero start (trial 0) k is nearly singular (global theta rotation, held only by the 1e-8
    // proximal term): two correct solves differ there by up to ~1e-6 (measured 2.9e-7 on this cube),
    // so the steps are compared at the random states.
    if (trial > 0) {
      EXPECT_LT((d - d_ref).norm() / d_ref.norm(), 1e-8) << "trial " << trial;
    }
    EXPECT_EQ(after.factorizations - before.factorizations, 1) << "trial " << trial;
    EXPECT_GE(after.krylov_iterations - before.krylov_iterations, 1) << "trial " << trial;
    if (trial > 0) {  // the pattern and the ordering of the first solve are reused
      EXPECT_EQ(after.analyze_seconds, before.analyze_seconds) << "trial " << trial;
      EXPECT_EQ(after.pattern_seconds, before.pattern_seconds) << "trial " << trial;
    }
  }
  EXPECT_EQ(schur.ldlt_fallbacks(), 0);
  EXPECT_EQ(schur.backend_name(), "cholmod_schur_spd+gmres");
}

}  // namespace
}  // namespace rsp
