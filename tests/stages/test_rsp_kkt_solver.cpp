// Tests of the rsp KKT linear solvers (issue 3, RSP_MATH 5.3): restarted GMRES, the positive
// definite Schur reformulation (kkt_schur.h) and KktSolver's methods on a real rsp KKT system.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <random>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/rsp/kkt_gmres.h"
#include "stages/rsp/kkt_schur.h"
#include "stages/rsp/rsp_integrability.h"
#include "stages/rsp/rsp_kkt_problem.h"
#include "stages/rsp/rsp_kkt_solver.h"
#include "stages/rsp/rsp_objective.h"
#include "stages/rsp/rsp_solver.h"
#include "stages/rsp/slot_matrix.h"

namespace rsp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using stages::rsp_detail::GmresResult;
using stages::rsp_detail::KktMethod;
using stages::rsp_detail::KktSchurSpd;
using stages::rsp_detail::KktSolver;

// Random saddle-point matrix [H, B^T; B, 0] (H SPD, B full row rank), full symmetric storage with
// an explicit zero dual diagonal like KktProblem's pattern.
core::SparseMatrix random_kkt(int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 + u(rng));
    const int j = (i + 1) % n;
    const double a = 0.3 * u(rng);
    t.emplace_back(i, j, a);
    t.emplace_back(j, i, a);
  }
  for (int r = 0; r < m; ++r) {
    for (int c : {r, (3 * r + 1) % n, (5 * r + 2) % n}) {
      const double b = (c == r ? 1.5 : 0.0) + u(rng);
      t.emplace_back(n + r, c, b);
      t.emplace_back(c, n + r, b);
    }
    t.emplace_back(n + r, n + r, 0.0);
  }
  core::SparseMatrix k(n + m, n + m);
  k.setFromTriplets(t.begin(), t.end());
  k.makeCompressed();
  return k;
}

TEST(RspKktGmres, ExactPreconditionerConvergesInOneIterationPerturbedOneToTolerance) {
  const core::SparseMatrix k = random_kkt(40, 25, 1);
  const MatrixXd kd = MatrixXd(k);
  const Eigen::PartialPivLU<MatrixXd> lu(kd);
  VectorXd b = VectorXd::LinSpaced(65, -1.0, 2.0);
  VectorXd x = VectorXd::Zero(65);
  GmresResult r = stages::rsp_detail::gmres_solve(k, [&](const VectorXd& v) { return VectorXd(lu.solve(v)); }, b, x,
                                                  1e-12, 50);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LT((k * x - b).norm() / b.norm(), 1e-12);
  // Preconditioner from a different matrix (10% perturbation of H): still reaches 1e-12.
  MatrixXd kp = kd;
  for (int i = 0; i < 40; ++i) kp(i, i) *= 1.1;
  const Eigen::PartialPivLU<MatrixXd> lup(kp);
  x.setZero();
  r = stages::rsp_detail::gmres_solve(k, [&](const VectorXd& v) { return VectorXd(lup.solve(v)); }, b, x, 1e-12, 50);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 1);
  EXPECT_LT(r.iterations, 30);
  EXPECT_LT((k * x - b).norm() / b.norm(), 1e-12);
  EXPECT_NEAR(r.relative_residual, (k * x - b).norm() / b.norm(), 1e-3 * r.relative_residual);
}

TEST(RspKktSchur, ApplyInvertsTheRegularizedKktMatrix) {
  const int n = 30, m = 18;
  const core::SparseMatrix k = random_kkt(n, m, 7);
  const double dc = 1e-3;
  KktSchurSpd schur(n);
  schur.factorize(k, dc);
  EXPECT_GT(schur.stats().nnz_factor, 0.0);
  MatrixXd kreg = MatrixXd(k);
  for (int r = 0; r < m; ++r) kreg(n + r, n + r) = -dc;
  const VectorXd rhs = VectorXd::LinSpaced(n + m, 1.0, -3.0);
  const VectorXd y = schur.apply(rhs);
  EXPECT_LT((kreg * y - rhs).norm() / rhs.norm(), 1e-12);
  // apply() keeps using the factorized B even after the caller changes k's values.
  core::SparseMatrix k2 = k;
  for (int q = 0; q < k2.nonZeros(); ++q) k2.valuePtr()[q] *= 2.0;
  const VectorXd y_again = schur.apply(rhs);
  EXPECT_LT((y_again - y).norm(), 1e-14 * y.norm());
  // Refactorization on the same pattern with new values.
  schur.factorize(k2, dc);
  MatrixXd kreg2 = MatrixXd(k2);
  for (int r = 0; r < m; ++r) kreg2(n + r, n + r) = -dc;
  EXPECT_LT((kreg2 * schur.apply(rhs) - rhs).norm() / rhs.norm(), 1e-12);
}

TEST(RspKktSchur, IndefiniteSchurComplementThrows) {
  // H negative definite and B with fewer rows than the primal block: S = H + B^T B / dc is indefinite.
  core::SparseMatrix k = random_kkt(20, 5, 3);
  for (int c = 0; c < 20; ++c)
    for (core::SparseMatrix::InnerIterator it(k, c); it; ++it)
      if (it.row() == c) it.valueRef() = -5.0;
  KktSchurSpd schur(20);
  EXPECT_THROW(schur.factorize(k, 1e-6), core::Error);
}

// Theta proximal weight that makes the plain Schur Cholesky of a small cube fail at the zero start.
constexpr double kTinyThetaProximal = 1e-10;  // 1e-11: dc x 1e4 fails too (dc x 1e5 .. 1e6 would do)

// The real rsp KKT system of a spherified cube (cube-chart cross field, default options).
struct RealKkt {
  core::Mesh mesh;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  stages::FrameField field;
  std::unique_ptr<stages::IntegrabilitySystem> sys;
  std::unique_ptr<stages::RspObjective> obj;
  std::vector<stages::rsp_detail::LinearRow> lin;
  std::vector<double> prox, mass;
  std::unique_ptr<stages::rsp_detail::KktProblem> kkt;
};

// theta_proximal >= 0 replaces options.proximal on the theta variables (a nearly singular zero start).
std::unique_ptr<RealKkt> make_real_kkt(int n, double theta_proximal = -1.0) {
  auto s = std::make_unique<RealKkt>();
  s->mesh = core::make_spherified_cube(n);
  core::normalize_area(s->mesh);
  s->topo = core::HalfedgeMesh(s->mesh.triangles, s->mesh.num_vertices());
  s->geom = core::compute_geometry(s->mesh, s->topo);
  std::vector<double> xi(s->topo.num_faces());
  for (int f = 0; f < s->topo.num_faces(); ++f) {
    core::Vec3 c = core::Vec3::Zero();
    for (int k = 0; k < 3; ++k) c += s->mesh.vertices.row(s->mesh.triangles(f, k)).transpose();
    int ax = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(c[k]) > std::abs(c[ax])) ax = k;
    core::Vec3 a1 = core::Vec3::Zero();
    a1[(ax + 1) % 3] = 1.0;
    xi[f] = s->geom.angle_in_face(f, a1);
  }
  s->field = stages::build_reference_frame(s->topo, s->geom, xi, {}, 0);
  stages::RspOptions options;
  s->sys = std::make_unique<stages::IntegrabilitySystem>(s->topo, s->geom, s->field,
                                                         stages::rsp_residual_edges(s->topo, {}, options.boundary_mode));
  s->obj = std::make_unique<stages::RspObjective>(s->topo, s->geom, s->field, options, stages::RspTargets{});
  s->lin.push_back({{{0, 1.0}}, 0.0});  // u gauge at vertex 0 (isometric Phi depends on u: harmless)
  const int nv = s->topo.num_vertices(), nf = s->topo.num_faces();
  s->prox.resize(2 * nv + nf);
  s->mass.resize(2 * nv + nf);
  for (int i = 0; i < nv; ++i)
    s->prox[i] = s->prox[nv + i] = options.proximal * s->geom.vertex_area[i], s->mass[i] = s->mass[nv + i] = s->geom.vertex_area[i];
  for (int f = 0; f < nf; ++f)
    s->prox[2 * nv + f] = (theta_proximal >= 0 ? theta_proximal : options.proximal) * s->geom.face_area[f],
    s->mass[2 * nv + f] = s->geom.face_area[f];
  s->kkt = std::make_unique<stages::rsp_detail::KktProblem>(*s->sys, *s->obj, s->lin, s->prox, s->mass);
  return s;
}

// x uniform from u, multipliers 1e-3 u (drawn in this order from rng): H ~ H_Phi, positive definite
// on ker B (the inertia and lagged-factorization tests; they draw large multipliers from rng next).
stages::rsp_detail::State small_multiplier_state(const stages::rsp_detail::KktProblem& kkt, std::mt19937& rng,
                                                 std::uniform_real_distribution<double>& u) {
  stages::rsp_detail::State st;
  st.x = VectorXd::Zero(kkt.num_variables());
  st.lambda = VectorXd::Zero(kkt.num_residual_rows() + kkt.num_linear_rows());
  for (int i = 0; i < st.x.size(); ++i) st.x[i] = u(rng);
  for (int i = 0; i < st.lambda.size(); ++i) st.lambda[i] = 1e-3 * u(rng);
  return st;
}

TEST(RspKktSolver, SchurAndLdltAgreeOnTheRealKktAtZeroAndRandomStates) {
  auto s = make_real_kkt(6);
  stages::rsp_detail::KktProblem& kkt = *s->kkt;
  KktSolver schur(KktMethod::schur), reuse(KktMethod::schur_reuse), ldlt(KktMethod::ldlt);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 3; ++trial) {
    stages::rsp_detail::State st;
    st.x = VectorXd::Zero(kkt.num_variables());
    st.lambda = VectorXd::Zero(kkt.num_residual_rows() + kkt.num_linear_rows());
    if (trial > 0) {  // random x and multipliers: H_G != 0, J depends on theta
      for (int i = 0; i < st.x.size(); ++i) st.x[i] = u(rng);
      for (int i = 0; i < st.lambda.size(); ++i) st.lambda[i] = 1e-3 * u(rng);
    }
    kkt.evaluate(st);
    const core::SparseMatrix& k = kkt.assemble(st);
    const VectorXd b = kkt.rhs(st);
    const VectorXd d1 = schur.solve(kkt, k, b, "test");
    const VectorXd d3 = reuse.solve(kkt, k, b, "test");
    const VectorXd d2 = ldlt.solve(kkt, k, b, "test");
    EXPECT_LT((k * d1 - b).norm() / b.norm(), 1e-12) << "trial " << trial;
    EXPECT_LT((k * d3 - b).norm() / b.norm(), 1e-12) << "trial " << trial;
    // Trial 0 (zero start, no features): a constant theta rotation is a near-null direction of K (only
    // the proximal term fixes it), so the two factorizations may differ along it by round-off times
    // cond(K); measured 8e-6 relative on an AVX-512 OpenBLAS, 1.6e-13 once the theta mean is removed.
    VectorXd diff = d1 - d2;
    const int nf = s->topo.num_faces(), t0 = kkt.num_variables() - nf;
    if (trial == 0) diff.segment(t0, nf).array() -= diff.segment(t0, nf).mean();
    EXPECT_LT(diff.norm() / d2.norm(), 1e-8) << "trial " << trial;
  }
  // Trial 0 is the zero start, where S is numerically semi-definite (theta rotation): the diagonal
  // shift keeps it on the Schur path, no LDL^T fallback.
  EXPECT_EQ(schur.ldlt_fallbacks(), 0);
  EXPECT_EQ(schur.lu_fallbacks(), 0);
  EXPECT_EQ(schur.backend_name(), "cholmod_schur_spd+gmres");
  EXPECT_EQ(ldlt.backend_name().rfind(core::have_suitesparse() ? "cholmod_ldlt" : "eigen_simplicial_ldlt", 0), 0u);
}

TEST(RspKktSolver, FullSolveMatchesLegacyPathAndCountsFactorizations) {
  // The whole Newton solve with the default (Schur) path and the legacy LDL^T path: same solution.
  auto s = make_real_kkt(8);
  stages::RspOptions options;
  setenv("RSP_KKT_METHOD", "ldlt", 1);
  const stages::RspSolution a = stages::solve_rsp(s->topo, s->geom, s->field, {}, options);
  unsetenv("RSP_KKT_METHOD");
  auto& tot = stages::rsp_detail::kkt_solver_totals();
  const int factor_before = tot.factorizations;
  const stages::RspSolution b = stages::solve_rsp(s->topo, s->geom, s->field, {}, options);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_EQ(b.linear_solver, "cholmod_schur_spd+gmres");
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(tot.factorizations - factor_before, b.iterations);  // one fresh factorization per Newton step
  double du = 0, dv = 0, dt = 0;
  for (size_t i = 0; i < a.u.size(); ++i) du = std::max(du, std::abs(a.u[i] - b.u[i]));
  for (size_t i = 0; i < a.v.size(); ++i) dv = std::max(dv, std::abs(a.v[i] - b.v[i]));
  for (size_t i = 0; i < a.theta.size(); ++i) dt = std::max(dt, std::abs(a.theta[i] - b.theta[i]));
  EXPECT_LT(std::max({du, dv, dt}), 1e-9);
  EXPECT_LT(b.max_residual, 1e-9);
}

TEST(RspKktSolver, InertiaTestAcceptsMinimumStepsAndRejectsSaddleSteps) {
  // Issue 8 (M9): the Newton-KKT step must only be taken as is when H is positive definite on
  // ker [J; A] (the KKT matrix has the inertia of a step towards a minimum). solve_if_convex() is that
  // test (positive definite Schur complement) and the solve in one.
  auto s = make_real_kkt(6);
  stages::rsp_detail::KktProblem& kkt = *s->kkt;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  stages::rsp_detail::State st = small_multiplier_state(kkt, rng, u);
  kkt.evaluate(st);
  KktSolver solver(KktMethod::schur);
  {  // small multipliers: H ~ H_Phi, positive definite on ker B: accepted, and an exact solve
    const core::SparseMatrix& k = kkt.assemble(st);
    const VectorXd b = kkt.rhs(st);
    VectorXd d;
    ASSERT_TRUE(solver.solve_if_convex(kkt, k, b, d, "test"));
    EXPECT_LT((k * d - b).norm() / b.norm(), 1e-12);
  }
  // Large multipliers: the theta-theta block of sum lambda Hess G_r (sign of lambda_r) dominates and
  // is indefinite on ker B: rejected. solve() still returns the (saddle-seeking) KKT solution.
  for (int i = 0; i < kkt.num_residual_rows(); ++i) st.lambda[i] = 50.0 * u(rng);
  kkt.evaluate(st);
  const VectorXd b = kkt.rhs(st);
  {
    const core::SparseMatrix& k = kkt.assemble(st);
    VectorXd d;
    EXPECT_FALSE(solver.solve_if_convex(kkt, k, b, d, "test"));
    const VectorXd d2 = KktSolver(KktMethod::ldlt).solve(kkt, k, b, "test");
    EXPECT_LT((k * d2 - b).norm() / b.norm(), 1e-9);
  }
  // A large enough proximal increase (delta' diag(A_i, A_i, A_f)) restores the inertia; the step
  // solves the corrected system exactly and has positive curvature.
  double extra = 1e-4;
  VectorXd d;
  while (extra < 1e12) {
    const core::SparseMatrix& k = kkt.assemble(st, extra);
    if (solver.solve_if_convex(kkt, k, b, d, "test")) {
      EXPECT_LT((k * d - b).norm() / b.norm(), 1e-12);
      EXPECT_GT(kkt.curvature(k, d), 0.0);
      break;
    }
    extra *= 8;
  }
  EXPECT_LT(extra, 1e12);
  EXPECT_GT(extra, 1e-4);  // the plain test failed above, so some increase was needed
}

TEST(RspKktSolver, InertiaCorrectionAndStepExpansionKeepTheSolutionAndDoNotCostIterations) {
  // Issue 8: with inertia correction and step expansion the solve reaches the same solution as the
  // authors' rule verbatim (both off), in at most as many Newton iterations.
  auto s = make_real_kkt(8);
  stages::RspOptions plain;  // the defaults: both off
  const stages::RspSolution a = stages::solve_rsp(s->topo, s->geom, s->field, {}, plain);
  stages::RspOptions expand;
  expand.step_expansion = true;
  expand.inertia_correction = true;
  const stages::RspSolution b = stages::solve_rsp(s->topo, s->geom, s->field, {}, expand);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_LE(b.iterations, a.iterations);
  EXPECT_EQ(a.inertia_corrections, 0);
  double diff = 0;
  for (size_t i = 0; i < a.u.size(); ++i) diff = std::max({diff, std::abs(a.u[i] - b.u[i]), std::abs(a.v[i] - b.v[i])});
  for (size_t i = 0; i < a.theta.size(); ++i) diff = std::max(diff, std::abs(a.theta[i] - b.theta[i]));
  EXPECT_LT(diff, 1e-8);
  std::printf("plain %d its, default %d its (%d inertia corrections)\n", a.iterations, b.iterations, b.inertia_corrections);
}

TEST(RspKktSolver, NearlySingularZeroStartFactorsWithALargerDcInsteadOfADiagonalShift) {
  // Issue 3: at the zero start of a mesh without fixed faces the global theta rotation is held only by
  // the proximal term; at 100k triangles its curvature is below the rounding of S ~ B^T B / dc and the
  // plain Cholesky fails (here forced on a small cube by a tiny theta proximal term). The second
  // attempt, dc x 1e4 without a shift, factors (a stronger test than the plain S, so the inertia test
  // passes) and preconditions GMRES in a few iterations; the session-7 order (diagonal shift 1e-10
  // next) needs many more.
  auto s = make_real_kkt(8, kTinyThetaProximal);
  stages::rsp_detail::KktProblem& kkt = *s->kkt;
  stages::rsp_detail::State st;
  st.x = VectorXd::Zero(kkt.num_variables());
  st.lambda = VectorXd::Zero(kkt.num_residual_rows() + kkt.num_linear_rows());
  kkt.evaluate(st);
  const core::SparseMatrix& k = kkt.assemble(st);
  const VectorXd b = kkt.rhs(st);
  auto& tot = stages::rsp_detail::kkt_solver_totals();
  KktSolver retry(KktMethod::schur), shifted(KktMethod::schur);
  shifted.set_retry_dc_scale(0.0);
  const stages::rsp_detail::KktSolverTotals t0 = tot;
  const VectorXd d1 = retry.solve(kkt, k, b, "test");
  const stages::rsp_detail::KktSolverTotals t1 = tot;
  const VectorXd d2 = shifted.solve(kkt, k, b, "test");
  const stages::rsp_detail::KktSolverTotals t2 = tot;
  EXPECT_LT((k * d1 - b).norm() / b.norm(), 1e-12);
  EXPECT_LT((k * d2 - b).norm() / b.norm(), 1e-12);
  EXPECT_EQ(t1.failed_factorizations - t0.failed_factorizations, 1);  // the plain S failed
  EXPECT_EQ(t2.failed_factorizations - t1.failed_factorizations, 1);
  EXPECT_EQ(retry.last_inertia(), 1);
  EXPECT_EQ(retry.ldlt_fallbacks() + shifted.ldlt_fallbacks(), 0);
  const int its_retry = t1.krylov_iterations - t0.krylov_iterations;
  const int its_shifted = t2.krylov_iterations - t1.krylov_iterations;
  EXPECT_LE(its_retry, 4);
  EXPECT_LT(its_retry, its_shifted);
  std::printf("GMRES iterations at the near-singular zero start: dc x 1e4 %d, shift 1e-10 %d\n", its_retry, its_shifted);
}

TEST(RspKktSolver, OneSolverServesSeveralSolvesAndReanalyzesOnlyANewPattern) {
  // solve_rsp's restart attempt reuses the KktSolver of the first attempt (begin_solve()): same
  // pattern -> no new pattern map or symbolic analysis; another pattern (another mesh) -> both redone,
  // and the solves stay exact.
  auto a = make_real_kkt(6);
  auto c = make_real_kkt(5);
  auto& tot = stages::rsp_detail::kkt_solver_totals();
  KktSolver solver(KktMethod::schur);
  auto solve_zero = [&](stages::rsp_detail::KktProblem& kkt) {
    stages::rsp_detail::State st;
    st.x = VectorXd::Constant(kkt.num_variables(), 0.1);
    st.lambda = VectorXd::Zero(kkt.num_residual_rows() + kkt.num_linear_rows());
    kkt.evaluate(st);
    const core::SparseMatrix& k = kkt.assemble(st);
    const VectorXd b = kkt.rhs(st);
    const VectorXd d = solver.solve(kkt, k, b, "test");
    return (k * d - b).norm() / b.norm();
  };
  EXPECT_LT(solve_zero(*a->kkt), 1e-12);
  const stages::rsp_detail::KktSolverTotals t1 = tot;
  solver.begin_solve();
  EXPECT_LT(solve_zero(*a->kkt), 1e-12);
  const stages::rsp_detail::KktSolverTotals t2 = tot;
  EXPECT_EQ(t2.analyze_seconds, t1.analyze_seconds);
  EXPECT_EQ(t2.pattern_seconds, t1.pattern_seconds);
  EXPECT_EQ(t2.factorizations - t1.factorizations, 1);
  solver.begin_solve();
  EXPECT_LT(solve_zero(*c->kkt), 1e-12);
  const stages::rsp_detail::KktSolverTotals t3 = tot;
  EXPECT_GT(t3.analyze_seconds, t2.analyze_seconds);
  EXPECT_GT(t3.pattern_seconds, t2.pattern_seconds);
  EXPECT_EQ(solver.ldlt_fallbacks(), 0);
}

TEST(RspKktSolver, LaggedFactorizationSolvesToTheToleranceAndKeepsTheInertiaTest) {
  // set_reuse_budget(): GMRES with the previous factorization before a fresh one. A nearby KKT matrix
  // is solved to 1e-12 without a factorization; a matrix that lost the inertia (large multipliers,
  // as in InertiaTestAcceptsMinimumStepsAndRejectsSaddleSteps) is still rejected by solve_if_convex.
  auto s = make_real_kkt(6);
  stages::rsp_detail::KktProblem& kkt = *s->kkt;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  stages::rsp_detail::State st = small_multiplier_state(kkt, rng, u);
  auto& tot = stages::rsp_detail::kkt_solver_totals();
  KktSolver solver(KktMethod::schur);
  solver.set_reuse_budget(30);
  VectorXd d;
  kkt.evaluate(st);
  {
    const core::SparseMatrix& k = kkt.assemble(st);
    ASSERT_TRUE(solver.solve_if_convex(kkt, k, kkt.rhs(st), d, "test"));
  }
  st.x += 0.02 * d.head(kkt.num_variables());  // a short Newton step
  st.lambda += 0.02 * d.tail(st.lambda.size());
  kkt.evaluate(st);
  const stages::rsp_detail::KktSolverTotals t1 = tot;
  {
    const core::SparseMatrix& k = kkt.assemble(st);
    const VectorXd b = kkt.rhs(st);
    ASSERT_TRUE(solver.solve_if_convex(kkt, k, b, d, "test"));
    EXPECT_LT((k * d - b).norm() / b.norm(), 1e-12);
  }
  const stages::rsp_detail::KktSolverTotals t2 = tot;
  EXPECT_EQ(t2.factorizations - t1.factorizations, 0);
  EXPECT_EQ(t2.reuses - t1.reuses, 1);
  for (int i = 0; i < kkt.num_residual_rows(); ++i) st.lambda[i] = 50.0 * u(rng);
  kkt.evaluate(st);
  {
    const core::SparseMatrix& k = kkt.assemble(st);
    EXPECT_FALSE(solver.solve_if_convex(kkt, k, kkt.rhs(st), d, "test"));
  }
  EXPECT_EQ(tot.reuses - t2.reuses, 0);
}

TEST(RspKktSolver, RepeatedMatrixSkipsTheFactorizationAndGivesBitwiseTheFreshStep) {
  // The merit line search's second-order correction re-solves with its step's KKT matrix: the held
  // factorization is reused (no new one), and the solution is bitwise that of a fresh solver; a
  // changed matrix (proximal increase) is factored again. Same for the LDL^T path.
  auto s = make_real_kkt(6);
  stages::rsp_detail::KktProblem& kkt = *s->kkt;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  stages::rsp_detail::State st = small_multiplier_state(kkt, rng, u);
  kkt.evaluate(st);
  auto& tot = stages::rsp_detail::kkt_solver_totals();
  for (KktMethod method : {KktMethod::schur, KktMethod::ldlt}) {
    KktSolver solver(method), fresh(method);
    const VectorXd b = kkt.rhs(st);
    VectorXd rc = VectorXd::Zero(b.size());  // a second right-hand side (constraint rows only)
    rc.tail(kkt.num_residual_rows() + kkt.num_linear_rows()) = b.tail(kkt.num_residual_rows() + kkt.num_linear_rows());
    const VectorXd d1 = solver.solve(kkt, kkt.assemble(st), b, "test");
    const stages::rsp_detail::KktSolverTotals t1 = tot;
    const core::SparseMatrix& k = kkt.assemble(st);  // bitwise the same values again
    const VectorXd d2 = solver.solve(kkt, k, rc, "test");
    const stages::rsp_detail::KktSolverTotals t2 = tot;
    EXPECT_EQ(t2.factorizations, t1.factorizations);
    EXPECT_EQ(t2.repeated_skipped - t1.repeated_skipped, 1);
    const VectorXd d2_fresh = fresh.solve(kkt, kkt.assemble(st), rc, "test");
    EXPECT_EQ((d2 - d2_fresh).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((k * d2 - rc).norm() / rc.norm(), 1e-12);
    const stages::rsp_detail::KktSolverTotals t3 = tot;
    const core::SparseMatrix& k_extra = kkt.assemble(st, 1e-3);
    const VectorXd d3 = solver.solve(kkt, k_extra, b, "test");
    EXPECT_EQ(tot.factorizations - t3.factorizations, 1);
    EXPECT_EQ(tot.repeated_skipped, t3.repeated_skipped);
    EXPECT_LT((k_extra * d3 - b).norm() / b.norm(), 1e-12);
    EXPECT_GT((d3 - d1).norm(), 0.0);
  }
}

TEST(RspSlotMatrix, PatternSlotsAndSumsEqualSetFromTriplets) {
  // SlotMatrix::finalize (counting sort by column) against Eigen's setFromTriplets on random entries
  // with duplicates: the same compressed pattern, and each slot adds into its (row, column) entry.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 30), cols = 1 + static_cast<int>(rng() % 30);
    const int count = static_cast<int>(rng() % 400);
    stages::rsp_detail::SlotMatrix a(rows, cols);
    std::vector<Eigen::Triplet<double, int>> trips;
    std::vector<double> vals;
    for (int e = 0; e < count; ++e) {
      const int r = static_cast<int>(rng() % rows), c = static_cast<int>(rng() % cols);
      a.add(r, c);
      vals.push_back(1.0 + e);
      trips.emplace_back(r, c, vals.back());
    }
    a.finalize();
    core::SparseMatrix ref(rows, cols);
    ref.setFromTriplets(trips.begin(), trips.end());
    ref.makeCompressed();
    a.set_zero();
    for (int e = 0; e < count; ++e) a.accumulate(e, vals[e]);
    const core::SparseMatrix& m = a.matrix();
    ASSERT_TRUE(m.isCompressed());
    ASSERT_EQ(m.nonZeros(), ref.nonZeros()) << "trial " << trial;
    for (int c = 0; c <= cols; ++c) EXPECT_EQ(m.outerIndexPtr()[c], ref.outerIndexPtr()[c]);
    for (int q = 0; q < ref.nonZeros(); ++q) {
      EXPECT_EQ(m.innerIndexPtr()[q], ref.innerIndexPtr()[q]);
      EXPECT_EQ(m.valuePtr()[q], ref.valuePtr()[q]);
    }
  }
}

}  // namespace
}  // namespace rsp
