#include "stages/rsp/rsp_solver.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "core/sparse_solver.h"
#include "stages/rsp/rsp_integrability.h"
#include "stages/rsp/rsp_objective.h"
#include "stages/rsp/rsp_kkt_problem.h"
#include "stages/rsp/kkt_schur.h"
#include "stages/rsp/rsp_kkt_solver.h"
#include "stages/rsp/rsp_feasibility.h"

namespace rsp::stages {
namespace {

using core::Error;
using rsp_detail::KktProblem;
using rsp_detail::LinearRow;
using rsp_detail::State;
using rsp_detail::max_abs;
using core::ErrorCode;
using Eigen::VectorXd;

void check_options(const RspOptions& o) {
  auto bad = [](const std::string& msg) { throw Error(ErrorCode::bad_config, "rsp: " + msg); };
  if (!(o.distortion_weight >= 0.0 && o.distortion_weight <= 1.0))
    bad("distortion_weight must lie in [0, 1], got " + std::to_string(o.distortion_weight));
  if (o.distortion < 0 || o.alignment < 0 || o.curvature < 0 || o.chebyshev < 0 || o.regularizer < 0)
    bad("objective weights (distortion, alignment, curvature, chebyshev, regularizer) must be >= 0");
  if (!(o.residual_tolerance > 0) || !(o.gradient_tolerance > 0)) bad("tolerances must be > 0");
  if (o.max_iterations < 1) bad("max_iterations must be >= 1, got " + std::to_string(o.max_iterations));
  if (!(o.proximal >= 0)) bad("proximal must be >= 0");
}

std::string residual_summary(const State& s) {
  std::ostringstream os;
  os.precision(3);
  os << std::scientific << "max|G| = " << s.max_res << ", ||grad L||_inf = " << s.max_grad << ", ||r||_2 = " << s.err;
  return os.str();
}

}  // namespace

std::vector<int> rsp_residual_edges(const core::HalfedgeMesh& topo, const std::vector<char>& edge_constrained,
                                    RspBoundaryMode mode) {
  std::vector<int> rows;
  for (int e = 0; e < topo.num_edges(); ++e) {
    const bool constrained = !edge_constrained.empty() && edge_constrained[e];
    if (topo.is_boundary_edge(e)) {
      if (mode == RspBoundaryMode::one_sided) rows.push_back(e);
    } else if (!constrained) {
      rows.push_back(e);
    }
  }
  return rows;
}

std::vector<char> rsp_fixed_faces(const core::HalfedgeMesh& topo, const std::vector<char>& edge_constrained,
                                  RspBoundaryMode mode) {
  std::vector<char> fixed(topo.num_faces(), 0);
  if (edge_constrained.empty()) return fixed;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (!edge_constrained[e]) continue;
    if (topo.is_boundary_edge(e) && mode == RspBoundaryMode::one_sided) continue;
    fixed[core::HalfedgeMesh::face(topo.edge_h0(e))] = 1;
    if (!topo.is_boundary_edge(e)) fixed[core::HalfedgeMesh::face(topo.edge_h1(e))] = 1;
  }
  return fixed;
}

RspSolution solve_rsp(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                      const std::vector<char>& edge_constrained, const RspOptions& options) {
  return solve_rsp(topo, geom, field, edge_constrained, options, RspTargets{});
}

namespace {

// One Newton-KKT solve from initial_guess with these options. restart_attempt: the inertia-corrected
// restart of solve_rsp (RspOptions::inertia_restart), whose no-progress stop applies in every mode
// from its first iteration (the corrected steps alone can crawl for max_iterations: wedge, 185 steps).
RspSolution solve_attempt(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                          const std::vector<char>& edge_constrained, const RspOptions& options,
                          const RspTargets& targets, const std::vector<double>& initial_guess,
                          bool restart_attempt, bool allow_early_restart, rsp_detail::KktSolver& kkt_solver,
                          bool feasibility_start = false) {
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t_start).count(); };
  check_options(options);
  const int nv = topo.num_vertices(), nf = topo.num_faces();
  const int n = 2 * nv + nf;
  if (!edge_constrained.empty() && static_cast<int>(edge_constrained.size()) != topo.num_edges())
    throw Error(ErrorCode::internal, "rsp: edge_constrained has " + std::to_string(edge_constrained.size()) +
                                         " entries for " + std::to_string(topo.num_edges()) + " edges");

  const IntegrabilitySystem sys(topo, geom, field, rsp_residual_edges(topo, edge_constrained, options.boundary_mode));
  const RspObjective obj(topo, geom, field, options, targets);
  const std::vector<char> fixed = rsp_fixed_faces(topo, edge_constrained, options.boundary_mode);

  // Initial guess (RSP_MATH 5.5): zero, or the caller's; fixed faces keep theta = 0.
  VectorXd x0 = VectorXd::Zero(n);
  if (!initial_guess.empty()) {
    if (static_cast<int>(initial_guess.size()) != n)
      throw Error(ErrorCode::internal, "rsp: initial guess has " + std::to_string(initial_guess.size()) +
                                           " values, expected 2|V| + |F| = " + std::to_string(n));
    for (int k = 0; k < n; ++k) x0[k] = initial_guess[k];
  }

  // Linear rows A x = b: fixed theta (paper 5.1.3), prescribed boundary values, gauge.
  std::vector<LinearRow> lin;
  int num_fixed = 0;
  for (int f = 0; f < nf; ++f)
    if (fixed[f]) {
      lin.push_back({{{2 * nv + f, 1.0}}, 0.0});
      x0[2 * nv + f] = 0.0;
      ++num_fixed;
    }
  bool rows_touch_u = false;
  if (options.boundary_mode == RspBoundaryMode::prescribed) {
    const bool per_vertex = !targets.boundary_values.empty();
    if (per_vertex && static_cast<int>(targets.boundary_values.size()) != nv)
      throw Error(ErrorCode::bad_config, "rsp: boundary_values has " + std::to_string(targets.boundary_values.size()) +
                                             " entries for " + std::to_string(nv) + " vertices");
    int count = 0;
    for (int i = 0; i < nv; ++i) {
      if (!topo.is_boundary_vertex(i)) continue;
      const double p = per_vertex ? targets.boundary_values[i] : options.prescribed_value;
      if (std::isnan(p)) continue;
      LinearRow row;
      row.rhs = p;
      switch (options.prescribed_quantity) {
        case RspPrescribedQuantity::u: row.coeffs = {{i, 1.0}}; x0[i] = p; break;
        case RspPrescribedQuantity::v: row.coeffs = {{nv + i, 1.0}}; x0[nv + i] = p; break;
        case RspPrescribedQuantity::u_minus_v: row.coeffs = {{i, 1.0}, {nv + i, -1.0}}; x0[i] = p + x0[nv + i]; break;
        case RspPrescribedQuantity::u_plus_v: row.coeffs = {{i, 1.0}, {nv + i, 1.0}}; x0[i] = p - x0[nv + i]; break;
      }
      rows_touch_u |= options.prescribed_quantity != RspPrescribedQuantity::v;
      lin.push_back(row);
      ++count;
    }
    if (count == 0)
      throw Error(ErrorCode::bad_config, "rsp: boundary_mode 'prescribed' but the mesh has no boundary vertex with a value");
  }
  RspSolution sol;
  // v = 0 at odd cones (RSP_MATH 3.4): removes the dependence on where their sign cut lies.
  // Only cones off the constraints: an odd cone on a constrained edge sits at a feature, where v is set
  // by the aligned geometry (pinning it there made S9 infeasible for the Newton solve).
  std::vector<char> pinned(nv, 0);
  if (options.pin_odd_cones && !field.vertex_odd_cone.empty())
    for (int i = 0; i < nv; ++i) {
      if (!field.vertex_odd_cone[i] || topo.is_boundary_vertex(i)) continue;
      // On a constrained edge the frame_field stage puts the odd cone's sign cut across a constrained
      // edge (no row sees it); elsewhere the cut follows the corner numbering, so pin v there.
      bool on_constraint = false, ring_fixed = true;
      for (const int* c = topo.vertex_corners_begin(i); c != topo.vertex_corners_end(i); ++c) {
        on_constraint |= !edge_constrained.empty() && edge_constrained[topo.edge(*c)] != 0;
        ring_fixed &= fixed[*c / 3] != 0;
      }
      // A cone whose whole ring is fixed (e.g. the barycentre of a triangle bounded by three feature
      // edges: octahedron, faceted CAD parts) has linear rows around it only; v_i = 0 there
      // over-determines them (octahedron: 24 rows on 20 free unknowns), so it stays free.
      pinned[i] = !on_constraint && !ring_fixed;
      if (ring_fixed && !on_constraint) ++sol.num_free_odd_cones;
    }
  for (int i = 0; i < nv; ++i)
      if (pinned[i]) {
        lin.push_back({{{nv + i, 1.0}}, 0.0});
        x0[nv + i] = 0.0;
        ++sol.num_pinned_odd_cones;
      }
  // Gauge (RSP_MATH 5.3): constant u is in ker J; pin one vertex when Phi leaves it free, shift at the end.
  int gauge_vertex = -1;
  if (!obj.depends_on_constant_u() && !rows_touch_u) {
    for (int i = 0; i < nv && gauge_vertex < 0; ++i)
      if (!topo.is_isolated_vertex(i)) gauge_vertex = i;
    if (gauge_vertex >= 0) {
      lin.push_back({{{gauge_vertex, 1.0}}, 0.0});
      const double shift = x0[gauge_vertex];
      for (int i = 0; i < nv; ++i) x0[i] -= shift;
      sol.gauge_u = true;
    }
  }
  const int mg = sys.num_rows(), ma = static_cast<int>(lin.size());
  sol.num_unknowns = n;
  sol.num_residual_rows = mg;
  sol.num_linear_rows = ma;
  sol.num_fixed_faces = num_fixed;
  if (mg + ma > n) {
    std::ostringstream os;
    os << "rsp: over-constrained: " << mg << " integrability rows + " << ma << " linear rows > " << n
       << " unknowns (too many fixed faces or prescribed values)";
    throw Error(ErrorCode::stage_failed, os.str());
  }
  if (feasibility_start) {
    // Feasibility restart (RspOptions::feasibility_restart): start from the Gauss-Newton projection.
    const rsp_detail::FeasibilityResult fr =
        rsp_detail::project_onto_constraints(sys, lin, x0, 30, 1e-3 * options.residual_tolerance);
    sol.feasibility_steps = fr.steps;
    sol.feasibility_start_residual = fr.final_max;
    if (options.verbose)
      std::fprintf(stderr, "rsp: feasibility projection: max residual %.3e -> %.3e in %d Gauss-Newton steps\n",
                   fr.initial_max, fr.final_max, fr.steps);
  }

  // Proximal metric delta diag(A_i, A_i, A_f) (RSP_MATH 5.2); unit weight on isolated vertices.
  std::vector<double> prox(n), mass(n);
  for (int i = 0; i < nv; ++i) {
    prox[i] = prox[nv + i] = geom.vertex_area[i] > 0 ? options.proximal * geom.vertex_area[i] : 1.0;
    mass[i] = mass[nv + i] = geom.vertex_area[i] > 0 ? geom.vertex_area[i] : 1.0;
  }
  for (int f = 0; f < nf; ++f) prox[2 * nv + f] = options.proximal * geom.face_area[f], mass[2 * nv + f] = geom.face_area[f];

  KktProblem kkt(sys, obj, lin, prox, mass);
  kkt_solver.begin_solve();  // shared by the attempts of solve_rsp: symbolic analyses kept
  if (options.verbose)
    std::fprintf(stderr,
                 "rsp: |V|=%d |F|=%d unknowns=%d integrability rows=%d linear rows=%d (fixed faces %d, gauge %s) "
                 "KKT %d x %d, solver %s\n",
                 nv, nf, n, mg, ma, num_fixed, sol.gauge_u ? "on" : "off", kkt.size(), kkt.size(),
                 kkt_solver.backend_name().c_str());

  State cur;
  cur.x = x0;
  cur.lambda = VectorXd::Zero(mg + ma);
  kkt.evaluate(cur);
  auto converged = [&](const State& s) {
    return s.max_res < options.residual_tolerance &&
           s.max_grad < options.gradient_tolerance * std::max(1.0, max_abs(s.grad_phi));
  };
  auto kkt_context = [&](int iteration) {
    return "Newton iteration " + std::to_string(iteration) + " (" + residual_summary(cur) + ")";
  };
  // Dual regularization (RspOptions::dual_regularization): the KKT matrix with -dc I in its dual block,
  // dc = tau min(1, ||r||_2) mean ||B_r||^2 / max H_ii, i.e. the step minimizes the quadratic model plus
  // ||J dx + G||^2 / (2 dc) instead of meeting J dx = -G exactly (Levenberg-Marquardt on the
  // constraints; IPOPT's delta_c). Bounded steps where the linearized rows are nearly dependent
  // (M4: the plain step grew 8x per iteration at v8702 / v8703); dc -> 0 with ||r||, so the local
  // convergence stays quadratic.
  core::SparseMatrix k_dual;
  double last_dual_reg = 0.0;
  auto regularize = [&](const core::SparseMatrix& k) -> const core::SparseMatrix& {
    if (!(options.dual_regularization > 0)) return k;
    const int* outer = k.outerIndexPtr();
    const int* inner = k.innerIndexPtr();
    const double* val = k.valuePtr();
    double h_max = 0, b2 = 0;
    for (int c = 0; c < n; ++c)
      for (int q = outer[c]; q < outer[c + 1]; ++q)
        if (inner[q] == c) h_max = std::max(h_max, std::abs(val[q]));
    for (int c = n; c < k.cols(); ++c)
      for (int q = outer[c]; q < outer[c + 1] && inner[q] < n; ++q) b2 += val[q] * val[q];
    const int m = static_cast<int>(k.cols()) - n;
    if (m == 0 || h_max == 0 || b2 == 0) return k;
    last_dual_reg = options.dual_regularization * std::min(1.0, cur.err) * (b2 / m) / h_max;
    k_dual = kkt.regularized(last_dual_reg);  // own copy: the solver reuses kkt's regularized() buffer
    return k_dual;
  };
  // Direct solve of the dual-regularized system through its exact primal Schur complement
  // S = H + B^T B / dc (kkt_schur.h with dc = last_dual_reg; the KktSolver's own Schur path uses a
  // far smaller dc, so GMRES preconditioned by it converges slowly on this matrix). Returns false
  // when S is not positive definite (the regularized step model is not convex: inertia test failed).
  // k: the unregularized KKT matrix of the same iterate (its dual block is ignored).
  std::unique_ptr<rsp_detail::KktSchurSpd> dual_schur;
  auto solve_dual = [&](const core::SparseMatrix& k, const VectorXd& b, VectorXd& d) {
    if (!dual_schur) dual_schur = std::make_unique<rsp_detail::KktSchurSpd>(n, core::SparseOrdering::nesdis);
    try {
      dual_schur->factorize(k, last_dual_reg, 0.0);
    } catch (const Error&) {
      return false;
    }
    d = dual_schur->apply(b);
    const VectorXd r = b - k_dual * d;  // one refinement step against the regularized matrix
    d += dual_schur->apply(r);
    return d.allFinite();
  };
  auto solve_kkt = [&](const core::SparseMatrix& k, const VectorXd& b, int iteration) {
    return kkt_solver.solve(kkt, k, b, "Newton iteration " + std::to_string(iteration) + " (" + residual_summary(cur) + ")");
  };
  // Authors' adaptive step rule (RSP_MATH 5.4): beta ~ 1/Lipschitz constant, persists across iterations.
  double beta = 1.0;
  const double rho = 0.9;
  // Merit fallback state (RSP_MATH 5.4 "Alternative"): penalty nu of Phi + nu ||G||_1 (non-decreasing)
  // and the last curvature correction.
  bool merit_mode = false;
  int switch_iteration = 0;
  std::string switch_reason;
  int slow_steps = 0;
  // |dx|_inf of the authors'-rule Newton step of each iteration (-1: none): the early restart
  // (RspOptions::early_restart) looks for steps that blow up while the rule stalls.
  std::vector<double> plain_step_norm;
  int blowup_iteration = 0;  // iteration the early-restart pattern was seen (0 = not seen)
  std::string blowup_note;
  // Inertia fallback state (RspOptions::inertia_fallback): engaged once the merit steps stall too.
  bool inertia_mode = false;
  int merit_slow = 0;
  std::string inertia_reason;
  int progress_base = 0;  // early stop: iterations before this one do not count (last escalation)
  double nu = 0.0, last_extra = 0.0;
  // Verbose diagnostics: where the Newton step is largest (u, v, theta, multipliers).
  auto describe_step = [&](const VectorXd& d) {
    int iu = 0, iv = 0, it_ = 0, il = 0;
    const double du = nv ? d.head(nv).cwiseAbs().maxCoeff(&iu) : 0.0;
    const double dv = nv ? d.segment(nv, nv).cwiseAbs().maxCoeff(&iv) : 0.0;
    const double dt = nf ? d.segment(2 * nv, nf).cwiseAbs().maxCoeff(&it_) : 0.0;
    const double dl = mg + ma ? d.tail(mg + ma).cwiseAbs().maxCoeff(&il) : 0.0;
    std::fprintf(stderr, "rsp:   step |du| %.2e @v%d  |dv| %.2e @v%d  |dtheta| %.2e @f%d  |dlambda| %.2e @row%d%s  |lambda| %.2e\n",
                 du, iu, dv, iv, dt, it_, dl, il < mg ? il : il - mg, il < mg ? "" : "(lin)", max_abs(cur.lambda));
    if (std::getenv("RSP_STEP_TOP") == nullptr) return;
    std::vector<int> idx(d.size());
    for (int k = 0; k < static_cast<int>(d.size()); ++k) idx[k] = k;
    const int top = std::min<int>(12, static_cast<int>(d.size()));
    std::partial_sort(idx.begin(), idx.begin() + top, idx.end(),
                      [&](int a, int b) { return std::abs(d[a]) > std::abs(d[b]); });
    std::fprintf(stderr, "rsp:   top:");
    for (int k = 0; k < top; ++k) {
      const int q = idx[k];
      if (q < nv) std::fprintf(stderr, " u%d", q);
      else if (q < 2 * nv) std::fprintf(stderr, " v%d", q - nv);
      else if (q < n) std::fprintf(stderr, " t%d", q - 2 * nv);
      else if (q < n + mg) std::fprintf(stderr, " G%d(e%d)", q - n, sys.row_edges()[q - n]);
      else std::fprintf(stderr, " A%d", q - n - mg);
      std::fprintf(stderr, "=%.2e", d[q]);
    }
    std::fprintf(stderr, "\n");
  };
  State trial, expanded, soc;
  int it = 0;
  std::string stop_reason;  // set when the solve ended early (line search failure)
  try {
  for (; it < options.max_iterations && !converged(cur); ++it) {
    double t = 0.0, extra = 0.0;
    bool merit_step = false;
    bool corrected = false;  // this iteration's Newton step failed the inertia test
    int plain_inertia = -1;  // inertia of the plain Newton step (free from the Schur path; -1 not tested)
    if (!merit_mode) {
      const core::SparseMatrix& k0 = kkt.assemble(cur);
      const core::SparseMatrix& k = regularize(k0);
      const bool dual = &k != &k0;
      VectorXd d;
      if (!options.inertia_correction) {
        if (dual && solve_dual(k0, kkt.rhs(cur), d)) {
          plain_inertia = 1;
        } else {
          d = solve_kkt(k, kkt.rhs(cur), it + 1);
          plain_inertia = kkt_solver.last_inertia();
        }
        if (plain_inertia != 1) ++sol.newton_steps_not_passing_inertia;
      } else if (!(dual ? solve_dual(k0, kkt.rhs(cur), d)
                        : kkt_solver.solve_if_convex(kkt, k, kkt.rhs(cur), d, kkt_context(it + 1)))) {
        // Inertia test failed (issue 8): H is not positive definite on ker [J; A], so the Newton step
        // may head for a saddle and, as the iterate moves, the KKT matrix turns singular (M9: steps
        // grew 30x per iteration at a fixed point). Fallback: the plain step is still taken when the
        // authors' rule accepts it at once and max|G| does not grow (S26: two such steps at iterations
        // 12-13 start the quadratic phase; M9's saddle step at iteration 6 tripled max|G|); otherwise an
        // inertia-corrected step with the merit line search
        // (below). The next iteration tries the plain Newton step again.
        plain_inertia = 0;
        d = kkt_solver.solve_indefinite(kkt, k, kkt.rhs(cur), kkt_context(it + 1));
        const double t0 = std::min(1.0, beta / cur.err);
        trial.x = cur.x + t0 * d.head(n);
        trial.lambda = cur.lambda + t0 * d.tail(mg + ma);
        kkt.evaluate(trial);
        const bool passes = std::isfinite(trial.err) && trial.max_res <= cur.max_res &&
                            (t0 == 1.0 ? trial.err < cur.err * cur.err / (2.0 * beta) : trial.err < cur.err - beta / 2.0);
        if (!passes) {
          corrected = true;
          ++sol.inertia_corrections;
        } else {
          ++sol.saddle_steps_kept;
        }
      } else {
        plain_inertia = 1;
      }
      plain_step_norm.resize(it + 1, -1.0);
      plain_step_norm[it] = max_abs(d.head(n));
      bool collapsed = false;
      if (!corrected) {
      if (options.verbose) describe_step(d);
      // The authors' acceptance test for step t = min(1, b / err) (RSP_MATH 5.4).
      auto accepts = [&](const State& s, double t_try, double b) {
        return std::isfinite(s.err) && (t_try == 1.0 ? s.err < cur.err * cur.err / (2.0 * b) : s.err < cur.err - b / 2.0);
      };
      bool first_trial = true;
      while (true) {
        t = std::min(1.0, beta / cur.err);
        trial.x = cur.x + t * d.head(n);
        trial.lambda = cur.lambda + t * d.tail(mg + ma);
        kkt.evaluate(trial);
        if (accepts(trial, t, beta)) {
          // Step expansion (issue 8): beta only grows by 1/rho per iteration, so after one bad step
          // (t ~ 1e-2) the rule crawls for dozens of iterations although much longer steps pass the
          // same test. When the first trial passes, double beta while the doubled step passes too
          // (cheap residual evaluations; the KKT factorization is not repeated).
          while (options.step_expansion && first_trial && t < 1.0) {
            const double b2 = std::min(2.0 * beta, cur.err);
            const double t2 = std::min(1.0, b2 / cur.err);
            expanded.x = cur.x + t2 * d.head(n);
            expanded.lambda = cur.lambda + t2 * d.tail(mg + ma);
            kkt.evaluate(expanded);
            if (!accepts(expanded, t2, b2)) break;
            std::swap(trial, expanded);
            beta = b2, t = t2;
          }
          beta /= rho;
          break;
        }
        first_trial = false;
        beta *= rho;
        if (t < 1e-12) {
          if (!options.merit_fallback)
            throw Error(ErrorCode::stage_failed, "rsp: line search collapsed (step < 1e-12) at Newton iteration " +
                                                     std::to_string(it + 1) + " (" + residual_summary(cur) + ")");
          collapsed = true;
          break;
        }
      }
      slow_steps = !collapsed && t < options.stall_step ? slow_steps + 1 : 0;
      }
      if (allow_early_restart && blowup_iteration == 0 && (collapsed || slow_steps >= options.stall_iterations)) {
        // Early restart (RspOptions::early_restart): the rule stalls because the Newton step grows
        // geometrically at a fixed point (M4: |dtheta| 0.21, 1.2, 8.6, 71 at iterations 10-13; M8 0.72,
        // 3.3, 14, 64; mambo_S1_evocube): nearly dependent linearized rows. The merit fallback still
        // runs (S25 converges 13 merit steps after such a stall), but with a third of the no-progress
        // window, so a hopeless first attempt hands over to the restart early (M4: 30+ merit iterations
        // to the no-progress stop otherwise; M8 about 10 s CPU per merit iteration).
        const int w = std::max(options.stall_iterations, 1);
        const double then = it >= w ? plain_step_norm[it - w] : -1.0;
        if (then > 0 && plain_step_norm[it] >= std::pow(3.0, w) * then) {
          blowup_iteration = it + 1;
          std::ostringstream os;
          os.precision(3);
          os << "the Newton steps blew up while the authors' rule stalled at iteration " << it + 1 << " (|dx|_inf "
             << std::scientific << then << " -> " << plain_step_norm[it] << " in " << w << " iterations)";
          blowup_note = os.str();
          if (options.verbose) std::fprintf(stderr, "rsp: %s: shortened no-progress window\n", blowup_note.c_str());
        }
      }
      if (options.merit_fallback && (collapsed || slow_steps >= options.stall_iterations)) {
        merit_mode = true;
        switch_iteration = it + 1;
        progress_base = it + 1;
        switch_reason = collapsed ? "collapsed" : "stalled";
        if (options.verbose)
          std::fprintf(stderr, "rsp: authors' step rule %s at iteration %d: switching to the merit line search\n",
                       switch_reason.c_str(), it + 1);
      }
      if (collapsed || corrected) {  // no step taken: redo this iteration with the merit line search
        merit_step = true;
      }
    } else {
      merit_step = true;
    }
    if (merit_step) {
      // SQP step with an inertia-free curvature test (Chiang & Zavala 2016): increase the proximal term
      // until dx^T (H + delta' M) dx >= kappa dx^T M dx, so dx is a descent direction of the l1 merit.
      // After a failed inertia test of the plain step (corrected), or once the inertia fallback has
      // engaged (the merit steps stalled too), the proximal term must also pass the inertia test
      // (positive definite Schur complement) and the search starts at extra_min. Before that the
      // curvature test alone decides (S26 crawls with the inertia test in every merit step).
      const double kappa = 1e-6, extra_min = 1e-4, extra_max = 1e12;
      bool done = false;
      while (!done) {
        const bool tested = corrected || inertia_mode;
        extra = last_extra / 4 >= extra_min ? last_extra / 4 : (tested ? extra_min : 0.0);
        VectorXd d;
        auto k_merit = [&]() -> const core::SparseMatrix& { return kkt.assemble(cur, extra); };
        while (true) {
          const core::SparseMatrix& k = kkt.assemble(cur, extra);
          const core::SparseMatrix& kr = regularize(k);
          const bool dual = &kr != &k;
          bool ok = true;
          if (tested && extra <= extra_max) {
            ok = dual ? solve_dual(k, kkt.rhs(cur), d) : kkt_solver.solve_if_convex(kkt, kr, kkt.rhs(cur), d, kkt_context(it + 1));
          } else if (!(dual && solve_dual(k, kkt.rhs(cur), d))) {
            d = solve_kkt(kr, kkt.rhs(cur), it + 1);
          }
          if (ok && kkt.curvature(k, d) >= kappa * kkt.mass_norm2(d)) break;
          extra = extra == 0.0 ? extra_min : 8.0 * extra;
          if (extra > (tested ? 8.0 * extra_max : extra_max))  // tested: one plain solve beyond extra_max
            throw Error(ErrorCode::stage_failed, "rsp: merit fallback could not make the KKT step a descent direction at "
                                                 "Newton iteration " + std::to_string(it + 1) + " (" + residual_summary(cur) + ")");
        }
        if (options.verbose) describe_step(d);
        last_extra = extra;
        const VectorXd dx = d.head(n);
        nu = std::max(nu, 1.5 * max_abs(cur.lambda + d.tail(mg + ma)) + 1e-12);
        const double phi0 = cur.phi + nu * KktProblem::infeasibility(cur);
        const double slope = cur.grad_phi.dot(dx) - nu * KktProblem::infeasibility(cur);  // D(merit; dx)
        t = 1.0;
        bool collapsed = false;
        // Full multiplier step (Nocedal & Wright 18.3, alpha_lambda = 1): lambda + dlambda is the QP's
        // multiplier estimate whatever the primal step length; with t * dlambda after short steps the
        // multipliers lag, the Lagrangian Hessian keeps the wrong curvature and the merit steps crawl
        // at a feasible, non-stationary point (M9: max|G| 1e-6, ||grad L|| 1e-3 for 30 its).
        const bool full_dual = options.full_dual_step;
        while (true) {
          trial.x = cur.x + t * dx;
          trial.lambda = cur.lambda + (full_dual ? 1.0 : t) * d.tail(mg + ma);
          kkt.evaluate(trial);
          const double phi_t = trial.phi + nu * KktProblem::infeasibility(trial);
          // Armijo on the merit; a full step that halves the KKT residual is also taken (local Newton
          // phase, avoids the Maratos effect of the l1 merit).
          const bool ok = std::isfinite(trial.err) &&
                          (phi_t <= phi0 + 1e-4 * t * std::min(slope, 0.0) || (t == 1.0 && trial.err < 0.5 * cur.err));
          if (ok) break;
          if (t == 1.0 && options.second_order_correction) {
            // Second-order correction (Nocedal & Wright 18.3): near feasibility the full step raises
            // |G| to second order and the l1 merit rejects it (Maratos effect; M9 and S26 then crawl at
            // t ~ 1e-3 with max|G| growing). Pull x + dx back towards G = 0 with the same KKT matrix.
            VectorXd rc(kkt.size());
            rc << VectorXd::Zero(n), -trial.g_res, -trial.a_res;
            const core::SparseMatrix& km = k_merit();
            const core::SparseMatrix& kmr = regularize(km);
            VectorXd dc;
            if (!(&kmr != &km && solve_dual(km, rc, dc))) dc = solve_kkt(kmr, rc, it + 1);
            soc.x = trial.x + dc.head(n);
            soc.lambda = trial.lambda;
            kkt.evaluate(soc);
            const double phi_c = soc.phi + nu * KktProblem::infeasibility(soc);
            ++sol.second_order_corrections;
            if (std::isfinite(soc.err) && (phi_c <= phi0 + 1e-4 * std::min(slope, 0.0) || soc.err < 0.5 * cur.err)) {
              std::swap(trial, soc);
              break;
            }
          }
          t *= 0.5;
          if (t < 1e-12) {
            collapsed = true;
            break;
          }
        }
        if (full_dual && !collapsed && t < 1.0) {
          // Safeguard: keep lambda + t dlambda when it leaves the smaller KKT residual (abc8: from the
          // singular zero-start KKT dlambda is garbage, ||grad L|| reached 1e20 with the full step).
          soc.x = trial.x;
          soc.lambda = cur.lambda + t * d.tail(mg + ma);
          kkt.evaluate(soc);
          if (!(trial.err <= soc.err)) std::swap(trial, soc);
        }
        if (tested) ++sol.inertia_steps;
        // Escalation (inertia_fallback): the merit line search collapsed or stalled as well.
        const bool can_escalate = options.inertia_fallback && !inertia_mode && merit_mode;
        if (collapsed && !can_escalate)
          throw Error(ErrorCode::stage_failed, "rsp: merit line search collapsed (step < 1e-12) at Newton iteration " +
                                                   std::to_string(it + 1) + " (" + residual_summary(cur) + ")");
        merit_slow = !collapsed && !tested && t < options.stall_step ? merit_slow + 1 : 0;
        if (can_escalate && (collapsed || merit_slow >= options.stall_iterations)) {
          inertia_mode = true;
          sol.inertia_fallback_iteration = it + 1;
          inertia_reason = collapsed ? "collapsed" : "stalled";
          progress_base = it + 1;
          if (options.verbose)
            std::fprintf(stderr, "rsp: merit line search %s at iteration %d: its steps must pass the inertia test from now on\n",
                         inertia_reason.c_str(), it + 1);
        }
        done = !collapsed;  // collapsed: redo this iteration with the inertia-tested merit step
      }
      ++sol.merit_steps;
    }
    std::swap(cur, trial);
    RspIteration log;
    log.iteration = it + 1;
    log.max_residual = cur.max_res;
    log.grad_lagrangian = cur.max_grad;
    log.kkt_residual = cur.err;
    log.step = t;
    log.objective = cur.phi;
    log.seconds = elapsed();
    log.merit = merit_step;
    log.extra_proximal = extra;
    sol.log.push_back(log);
    if (options.verbose) {
      char tag[96] = "";
      if (merit_step)
        std::snprintf(tag, sizeof tag, "  merit (%s %.1e)", corrected || inertia_mode ? "inertia-tested proximal" : "curvature correction", extra);
      else if (plain_inertia >= 0)
        std::snprintf(tag, sizeof tag, "  (Newton step %s the inertia test)", plain_inertia ? "passes" : "fails");
      std::fprintf(stderr, "rsp: it %3d  max|G| %.3e  |grad L| %.3e  |r| %.3e  t %.3g  Phi %.8g  %.2fs%s\n",
                   log.iteration, log.max_residual, log.grad_lagrangian, log.kkt_residual, t, log.objective, log.seconds,
                   tag);
    }
    // Early stop (RspOptions::stall_stop_iterations): no fallback is left to engage and ||r||_2 has not
    // halved within the last stall_stop_iterations iterations (each mode gets that many after it engaged).
    // The merit steps escalate to the inertia fallback after a third of that window without progress
    // (M9: t = 0.25, 4e-3, 1e-3 in turn for 30 its, which the consecutive-slow-step count misses).
    const int window = options.stall_stop_iterations;
    double before = std::numeric_limits<double>::infinity(), recent = before;
    auto no_progress = [&](int w) {  // ||r||_2 not halved in the last w iterations (since progress_base)
      if (w <= 0 || it + 1 - progress_base < w || converged(cur)) return false;
      const int last = static_cast<int>(sol.log.size()) - 1;
      before = recent = std::numeric_limits<double>::infinity();
      for (int q = 0; q <= last; ++q) {
        double& best = q <= last - w ? before : recent;
        best = std::min(best, sol.log[q].kkt_residual);
      }
      return recent > 0.5 * before;
    };
    // The feasibility restart engages the inertia test at the first merit iteration without progress.
    const int inertia_window = feasibility_start ? 1 : std::max(window / 3, 1);
    if (options.inertia_fallback && merit_mode && !inertia_mode && no_progress(inertia_window)) {
      inertia_mode = true;
      sol.inertia_fallback_iteration = it + 1;
      inertia_reason = "made no progress";
      progress_base = it + 1;
      if (options.verbose)
        std::fprintf(stderr, "rsp: merit line search made no progress for %d iterations: its steps must pass the inertia "
                     "test from iteration %d on\n", inertia_window, it + 2);
    }
    const bool last_resort = restart_attempt || !options.merit_fallback || blowup_iteration > 0 ||
                             (merit_mode && (!options.inertia_fallback || inertia_mode));
    const int stop_window = blowup_iteration > 0 ? std::max(window / 3, 1) : window;
    if (last_resort && no_progress(stop_window)) {
      std::ostringstream os;
      os.precision(3);
      os << "rsp: no progress: the KKT residual ||r||_2 stayed at " << std::scientific << recent << " over the last "
         << stop_window << " Newton iterations (best before: " << before << "; "
         << (blowup_iteration > 0 ? blowup_note + ": early restart" : std::string("no fallback left to engage"))
         << "), stopped at iteration " << it + 1 << " (" << residual_summary(cur) << ")";
      ++it;  // this iteration's step was taken
      throw Error(ErrorCode::stage_failed, os.str());
    }
  }
  } catch (const Error& ex) {
    if (ex.code() != ErrorCode::stage_failed) throw;
    stop_reason = ex.what();  // the worst row is added below; thrown there when throw_on_failure
  }
  sol.linear_solver = kkt_solver.backend_name();
  sol.lu_fallbacks = kkt_solver.lu_fallbacks();
  sol.converged = converged(cur);
  sol.iterations = it;
  sol.max_residual = cur.max_res;
  sol.grad_lagrangian = cur.max_grad;
  sol.objective = cur.phi;
  if (!sol.converged) {
    // Locate the worst integrability row (diagnostics: feature configurations the constraints cannot meet).
    std::ostringstream where;
    if (mg > 0) {
      int r = 0;
      cur.g_res.cwiseAbs().maxCoeff(&r);
      const int e = sys.row_edges()[r], h0 = topo.edge_h0(e);
      const int f0 = core::HalfedgeMesh::face(h0);
      const int f1 = topo.is_boundary_edge(e) ? -1 : core::HalfedgeMesh::face(topo.edge_h1(e));
      int near_fixed = 0;
      for (int v : {topo.from(h0), topo.to(h0)})
        for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c)
          near_fixed += fixed[*c / 3];
      where.precision(3);
      where << "; worst row: edge " << e << " (vertices " << topo.from(h0) << ", " << topo.to(h0) << "), |G| = "
            << std::abs(cur.g_res[r]) << ", faces " << f0 << (fixed[f0] ? " fixed" : " free");
      if (f1 >= 0) where << " / " << f1 << (fixed[f1] ? " fixed" : " free");
      where << ", " << near_fixed << " fixed face corners at its end points";
    }
    sol.failure = stop_reason.empty() ? "rsp: no convergence after " + std::to_string(it) + " Newton iterations (" +
                                            residual_summary(cur) + ")" + where.str()
                                      : stop_reason + where.str();
    if (options.throw_on_failure) throw Error(ErrorCode::stage_failed, sol.failure);
  }
  VectorXd x = cur.x;
  // Fixed faces hold theta = 0 as linear rows, satisfied to rounding by the refined solves: snap them.
  for (int f = 0; f < nf; ++f)
    if (fixed[f]) x[2 * nv + f] = 0.0;
  for (int i = 0; i < nv; ++i)
    if (pinned[i]) x[nv + i] = 0.0;
  if (sol.gauge_u) {  // Phi and G are invariant under constant u: report the area-weighted mean-zero u.
    double su = 0, sa = 0;
    for (int i = 0; i < nv; ++i) su += geom.vertex_area[i] * x[i], sa += geom.vertex_area[i];
    for (int i = 0; i < nv; ++i) x[i] -= su / sa;
  }
  sol.u.assign(x.data(), x.data() + nv);
  sol.v.assign(x.data() + nv, x.data() + 2 * nv);
  sol.theta.assign(x.data() + 2 * nv, x.data() + n);
  sol.seconds = elapsed();
  {  // Which globalization was used (issue 8): always in the stage log and in RspSolution::globalization.
    std::ostringstream g;
    g.precision(2);
    double max_extra = 0;
    for (const RspIteration& l : sol.log) max_extra = std::max(max_extra, l.extra_proximal);
    if (sol.merit_steps == 0) {
      g << "authors' step rule";
    } else if (sol.merit_steps == sol.inertia_corrections && switch_iteration == 0) {
      g << "authors' step rule with " << sol.inertia_corrections << " inertia-corrected merit steps (proximal increase up to "
        << std::scientific << max_extra << ")";
    } else {
      g << "merit line search fallback (authors' rule " << switch_reason << " at iteration " << switch_iteration
        << "; " << sol.merit_steps << " merit steps";
      if (sol.inertia_corrections > 0) g << ", " << sol.inertia_corrections << " after a failed inertia test";
      if (sol.inertia_fallback_iteration > 0)
        g << "; inertia fallback: merit steps " << inertia_reason << " at iteration " << sol.inertia_fallback_iteration
          << ", " << sol.inertia_steps << " inertia-tested steps";
      if (max_extra > 0) g << "; proximal increase up to " << std::scientific << max_extra;
      g << ")";
    }
    sol.globalization = g.str();
    std::ostringstream os;
    os.precision(3);
    os << "rsp: " << (sol.converged ? "converged" : "NOT converged") << " in " << it << " Newton iterations, max|G| "
       << std::scientific << sol.max_residual << ", globalization: " << sol.globalization;
    if (sol.num_free_odd_cones > 0) os << ", " << sol.num_free_odd_cones << " odd cones with a fixed ring left unpinned";
    core::log_info(os.str());
  }
  if (options.verbose)
    std::fprintf(stderr, "rsp: %s in %d iterations, max|G| %.2e, %.3fs\n", sol.converged ? "converged" : "NOT converged",
                 it, sol.max_residual, sol.seconds);
  return sol;
}

}  // namespace

RspSolution solve_rsp(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                      const std::vector<char>& edge_constrained, const RspOptions& options,
                      const RspTargets& targets, const std::vector<double>& initial_guess) {
  // Restart policy (RspOptions::inertia_restart, issue 8): the default steps first, so every solve that
  // converges with them is unchanged; when they fail (no progress, line search collapse, no convergence
  // in max_iterations) a second solve from the same initial x with every Newton step inertia-tested.
  // Not the other order: the corrected steps stall where the plain ones converge (wedge of
  // FrameFieldWedges.NarrowSectorBecomesAQuadCorner), and the plain steps do not recover from their
  // stalled iterate (no progress at it 70), hence a restart rather than a switch.
  const bool may_restart = options.inertia_restart && !options.inertia_correction;
  const bool may_project = may_restart && options.feasibility_restart && options.merit_fallback;
  RspOptions first = options;
  if (may_restart || may_project) first.throw_on_failure = false;
  // One KKT solver for all attempts: the restarts reuse the Schur pattern map and the symbolic
  // analysis of the first (1.2 s CPU at 50k triangles).
  rsp_detail::KktSolver kkt_solver;
  RspSolution sol = solve_attempt(topo, geom, field, edge_constrained, first, targets, initial_guess, false,
                                  may_restart && options.early_restart, kkt_solver);
  if (sol.converged) return sol;
  // Feasibility restart (RspOptions::feasibility_restart): the last attempt, after `failed` (attempt 1
  // or 2, whose record it keeps in the message).
  auto project_restart = [&](RspSolution failed) -> RspSolution {
    if (!may_project) {
      if (options.throw_on_failure) throw Error(ErrorCode::stage_failed, failed.failure);
      return failed;
    }
    core::log_info("rsp: attempt " + std::to_string(failed.attempts) + " failed: restarting from the Gauss-Newton "
                   "projection of the initial x onto the constraints (" + failed.failure + ")");
    RspOptions third = options;
    third.inertia_correction = false;
    third.throw_on_failure = false;
    RspSolution last =
        solve_attempt(topo, geom, field, edge_constrained, third, targets, initial_guess, false, false, kkt_solver, true);
    last.attempts = failed.attempts + 1;
    const int earlier_its = failed.iterations + (failed.attempts == 2 ? failed.first_attempt_iterations : 0);
    last.earlier_attempts_iterations = earlier_its;
    last.first_attempt_iterations = failed.attempts == 2 ? failed.first_attempt_iterations : failed.iterations;
    last.first_attempt_seconds = failed.attempts == 2 ? failed.first_attempt_seconds : failed.seconds;
    last.first_attempt_failure = failed.attempts == 2 ? failed.first_attempt_failure : failed.failure;
    last.seconds += failed.seconds;
    last.lu_fallbacks += failed.lu_fallbacks;
    last.newton_steps_not_passing_inertia = failed.newton_steps_not_passing_inertia;
    std::ostringstream g;
    g.precision(2);
    g << "feasibility restart " << (last.converged ? "converged" : "failed") << " (attempt " << last.attempts
      << ", from a Gauss-Newton projection: " << last.feasibility_steps << " steps to max residual " << std::scientific
      << last.feasibility_start_residual << "; " << earlier_its << " iterations of the earlier attempts failed: "
      << failed.globalization << "): " << last.globalization;
    last.globalization = g.str();
    if (!last.converged) {
      last.failure = failed.failure + "; then attempt " + std::to_string(last.attempts) +
                     " (feasibility restart from a Gauss-Newton projection) failed too: " + last.failure;
      if (options.throw_on_failure) throw Error(ErrorCode::stage_failed, last.failure);
    }
    return last;
  };
  if (!may_restart) {
    if (options.throw_on_failure) throw Error(ErrorCode::stage_failed, sol.failure);
    return sol;
  }
  const double restart_tau = options.restart_dual_regularization > 0 ? options.restart_dual_regularization
                                                                      : options.dual_regularization;
  if (sol.newton_steps_not_passing_inertia == 0 && !(options.restart_dual_regularization > 0)) {
    // Every Newton step of the authors' rule passed the inertia test, and the merit steps do not
    // depend on inertia_correction: the restart would repeat the same steps (M4, mambo_S1_evocube).
    sol.globalization += "; no inertia-corrected restart: every Newton step passed the inertia test, so it "
                         "would repeat the same steps";
    return project_restart(sol);
  }
  core::log_info("rsp: attempt 1 (default steps) failed after " + std::to_string(sol.iterations) +
                 " Newton iterations: restarting from the initial x with inertia_correction (" + sol.failure + ")");
  RspOptions second = options;
  second.inertia_correction = true;
  second.dual_regularization = restart_tau;
  second.throw_on_failure = false;
  RspSolution again =
      solve_attempt(topo, geom, field, edge_constrained, second, targets, initial_guess, true, false, kkt_solver);
  again.attempts = 2;
  again.first_attempt_iterations = sol.iterations;
  again.first_attempt_seconds = sol.seconds;
  again.first_attempt_failure = sol.failure;
  again.seconds += sol.seconds;
  again.lu_fallbacks += sol.lu_fallbacks;
  again.newton_steps_not_passing_inertia = sol.newton_steps_not_passing_inertia;  // attempt 1's (the reason to restart)
  std::ostringstream tau;
  tau.precision(2);
  if (restart_tau > 0) tau << ", dual regularization " << std::scientific << restart_tau;
  again.globalization = "inertia-corrected restart " + std::string(again.converged ? "converged" : "failed") +
                        " (attempt 2" + tau.str() + "; attempt 1 with the default steps failed after " +
                        std::to_string(sol.iterations) + " iterations, " + sol.globalization + "): " + again.globalization;
  if (!again.converged) {
    again.failure = "rsp: both attempts failed; attempt 1 (default steps): " + sol.failure +
                    "; attempt 2 (restart with inertia_correction): " + again.failure;
    return project_restart(again);
  }
  return again;
}

}  // namespace rsp::stages
