// Options, extra per-element inputs and result of the `rsp` stage (paper 4.1, 5.1; RSP_MATH 3-5).
#pragma once
#include <string>
#include <vector>

namespace rsp::stages {

// How boundary edges enter the solve (paper 5.1.3, RSP_MATH 3.3). Interior constrained (feature)
// edges are always aligned: no residual row, theta fixed on their two faces.
enum class RspBoundaryMode {
  aligned,     // constrained boundary edges: no residual row, theta = 0 on their faces (default)
  one_sided,   // every boundary edge gets the one-sided row G_e = P_h0; theta free on boundary faces
  prescribed,  // aligned, plus prescribed_quantity = p at every boundary vertex
};

// Quantity prescribed at boundary vertices in RspBoundaryMode::prescribed (paper 5.1.3).
enum class RspPrescribedQuantity {
  u,          // log area factor
  v,          // log aspect factor (vertex value = value in the first corner of its ring)
  u_minus_v,  // log normal length
  u_plus_v,   // log tangent length
};

// What the stage computes.
enum class RspMethod {
  newton,           // the RSP solve: Newton on the KKT system (default)
  reference_frame,  // no solve: u = v = theta = 0, the raw feature-aligned reference frame is handed to
                    // integration as it is (a quality baseline for benchmarks and the CI gate, issue 7)
};

struct RspOptions {
  RspMethod method = RspMethod::newton;
  // Objective Phi: weighted sum of the terms below (paper 5.1.1, 5.1.2, 6.4.2, 6.6; RSP_MATH 5.1).
  double distortion = 1.0;          // weight of 2[(1-w) sum A_i u_i^2 + w sum A_i v_i^2]
  double distortion_weight = 0.5;   // w in [0,1]: 0 area-preserving, 0.5 isometric, 1 conformal
  double alignment = 0.0;           // weight of sum A_f theta_f^2 (stay close to the reference field)
  double curvature = 0.0;           // weight of sum A_f theta_f^2 + sum A_i (v_i - v0_i)^2 (needs RspTargets::aspect)
  double chebyshev = 0.0;           // weight of sum A_f r_f^2, r_f = -2 u_f + log(e^{2v_f} + e^{-2v_f})
  double regularizer = 1e-2;        // epsilon of eps v^T L_s v (corner-signed Dirichlet; 1e-4 suits chebyshev)
  // Boundary handling.
  RspBoundaryMode boundary_mode = RspBoundaryMode::aligned;        // see RspBoundaryMode
  RspPrescribedQuantity prescribed_quantity = RspPrescribedQuantity::u;  // quantity for mode prescribed
  double prescribed_value = 0.0;    // constant p when RspTargets::boundary_values is empty
  // v = 0 at odd cones (RSP_MATH 3.4 "Optional"): their corner signs cannot be consistent, so the
  // sign cut around each odd cone sits where the corner walk started (vertex / face numbering);
  // with v_i = 0 there the discrete problem no longer depends on it (vertex-order independence,
  // issue 8). v -> 0 at odd cones in the smooth limit anyway (|v| ~ 0.02-0.04 measured).
  // Cones on a constrained edge, and cones whose whole ring is fixed (feature-aligned), are not pinned.
  bool pin_odd_cones = true;
  // Newton-KKT (RSP_MATH 5.2-5.4).
  double residual_tolerance = 1e-9;  // converged when max|G| and max|A x - b| are below this ...
  double gradient_tolerance = 1e-9;  // ... and ||grad L||_inf < this * max(1, ||grad Phi||_inf)
  int max_iterations = 200;          // Newton iteration cap (authors' itmax)
  double proximal = 1e-8;            // delta of the proximal term delta diag(A_i, A_i, A_f)
  // Globalization fallback (RSP_MATH 5.4 "Alternative"): when the authors' step rule accepts steps
  // t < stall_step on stall_iterations consecutive iterations, or collapses (t < 1e-12), the solve
  // switches to an l1-merit SQP line search (Phi + nu ||G||_1, Armijo) with an inertia-free
  // curvature correction of the proximal term. false: the authors' rule only (collapse = error).
  bool merit_fallback = true;
  // Config key rsp.step_expansion: step expansion in the authors' rule (double beta while the longer step
  // passes the same acceptance test). Off by default: it halves the iterations on spot, M1, M2, bunny
  // and armadillo_50k, but sends M6 towards a singular KKT matrix (stall at max|G| 4e-3).
  bool step_expansion = false;
  // Config key rsp.inertia_correction: inertia test of every Newton step (positive definite primal Schur complement,
  // RSP_MATH 5.3); a step that fails it is replaced by an inertia-corrected one (proximal increase)
  // taken with the merit line search (false = the plain KKT step whatever its inertia). Since session 5
  // the test is the Schur path's own Cholesky at shift 0 (free; it used to be a second factorization at
  // shift 1e-10 that slowed GMRES, M6 1.8 -> 4.4 s CPU), so solves whose Newton steps pass it take
  // exactly the plain steps (spot, M2, M6, fandisk, S8: same its and CPU; random-start spot 20 its).
  // It makes M9 (31 its) and cow (33 its) converge, but it is still OFF by default: on the synthetic
  // 20 deg wedge of FrameFieldWedges.NarrowSectorBecomesAQuadCorner it takes 185 inertia-corrected merit
  // steps and fails after 200 its (max|G| 4.4e-5), where the plain steps converge in 27 its (lead's
  // measurement, session 5). Since session 6 the default reaches them by a restart (inertia_restart below).
  bool inertia_correction = false;
  // Config key rsp.inertia_restart (issue 8): when the solve with inertia_correction off fails (no
  // progress over stall_stop_iterations, line search collapse, max_iterations), it is restarted once
  // from the initial x with inertia_correction on; that attempt stops after stall_stop_iterations
  // without progress in any mode. Solves that converge at once are unchanged (same steps). M9: 31 its
  // after the failed attempt, cow 33. RspSolution::attempts / globalization say which attempt converged.
  // No restart when every Newton step of the failed attempt passed the inertia test (same steps again).
  bool inertia_restart = true;
  // Config key rsp.inertia_fallback: escalation of the merit fallback (issues 3, 8). When its line search
  // stalls too (stall_iterations consecutive merit steps t < stall_step) or collapses, every further merit
  // step must also pass the inertia test (proximal increased until the primal Schur complement is
  // positive definite, RSP_MATH 5.3), so the steps stop heading for a saddle (M9, cow). Engages only
  // after both step rules stalled: solves that converge with them take the same steps.
  bool inertia_fallback = true;
  // Config key rsp.second_order_correction: in the merit line search, a rejected full step is retried
  // with a second-order correction towards G = 0 (one extra KKT solve; Maratos effect near feasibility,
  // where M9 and S26 crawled at t ~ 1e-3). Only merit steps use it: the authors' rule is unaffected.
  bool second_order_correction = true;
  // Config key rsp.full_dual_step: merit steps update the multipliers by the full dlambda whatever the
  // primal step length (the QP's multiplier estimate); false = t * dlambda like the authors' rule.
  bool full_dual_step = true;
  // Config key rsp.dual_regularization (issues 3, 8): tau of the dual regularization -dc I of every KKT
  // step, dc = tau min(1, ||r||_2) mean ||B_r||^2 / max H_ii (Levenberg-Marquardt on the constraints,
  // IPOPT's delta_c): bounded steps where the linearized rows are nearly dependent. 0 = off (exact
  // J dx = -G, the authors' steps). Off by default: on M4 / mambo_S1_evocube (session 7) tau 1e-4 leaves
  // the path unchanged (same stall), tau 1 and 100 stall earlier (penalty-like linear convergence).
  double dual_regularization = 0.0;
  // Config key rsp.restart_dual_regularization (issues 3, 8): dual_regularization of the restart
  // (inertia_restart); > 0 also restarts when every Newton step of the failed attempt passed the
  // inertia test (the restart's steps differ then). 0 = the session-6 restart (default; see above).
  double restart_dual_regularization = 0.0;
  // Config key rsp.early_restart (issues 3, 8): when the authors' step rule of the first attempt stalls
  // while its Newton steps blow up (|dx|_inf grown 3x per iteration over stall_iterations iterations:
  // nearly dependent linearized rows; M4, M8, mambo_S1_evocube, cow, M9), the merit fallback still runs
  // (S25 converges 13 merit steps after such a stall) but the first attempt's no-progress stop uses a
  // third of stall_stop_iterations (10), so a hopeless first attempt hands over to the restart early
  // (M4 47 -> 27 its, cow 59 -> 27, M9 89 -> 78, evocube 45 -> 25). Steps are unchanged: solves that
  // converge in the first attempt are bit-identical. Only with inertia_restart.
  bool early_restart = true;
  // Config key rsp.feasibility_restart (issues 3, 8): when the default attempt and the inertia-corrected
  // restart have both failed (or the restart was skipped), a last attempt starts from the Gauss-Newton
  // projection of the initial x onto G = 0, A x = b (rsp_feasibility.h; minimum-norm steps), with the
  // authors' rule first and, once in the merit fallback, inertia-tested merit steps from the first merit
  // iteration that does not halve ||r||_2 (instead of after a third of stall_stop_iterations). MAMBO M8
  // without remeshing (43036 faces, session 9): attempt 1 stops after 37 its at max|G| 2.4e-5, attempt 2
  // after 51 at 5.4e-3 (Phi 0.689), the third converges in 27 its (after 7 Gauss-Newton steps) to Phi
  // 0.68825. Solves that converge in attempt 1 or 2 are unchanged. Last, not second: on M9 it fails
  // (82 its) where the inertia-corrected restart converges (31). Part of the restart policy: only with
  // inertia_restart (and merit_fallback).
  bool feasibility_restart = true;
  // Config key rsp.retry_with_sliver_flips (issue 8), read by the pipeline (pipeline/runner.cpp), not
  // by solve_rsp: when the rsp stage fails, features runs again with refine_flip_slivers = true and
  // frame_field and rsp after it, once. The solves that fail stall at near-degenerate triangles of the
  // features refinement (cheburashka 176-degree face: converges in 10 its with the flips; M4 12, M5 12;
  // session-8 rsp note). Not the features default: M9 fails with the flips (converges without).
  bool retry_with_sliver_flips = true;
  double stall_step = 1e-2;
  int stall_iterations = 3;
  // Config key rsp.stall_stop_iterations: early stop (stage error) when the KKT residual ||r||_2 has not
  // fallen below half its best value of this many iterations earlier, once every fallback is engaged
  // (a hopeless solve ends in bounded time instead of max_iterations slow iterations). 0 = off.
  int stall_stop_iterations = 30;
  bool verbose = false;              // one line per iteration on stderr
  // Not a config key: false returns the last iterate with converged = false instead of throwing
  // (diagnostics in benchmarks and tests).
  bool throw_on_failure = true;
};

// Per-element inputs some options need (empty when unused).
struct RspTargets {
  std::vector<double> aspect;          // #V: v0_i = 1/2 log|k1/k2| for the curvature objective
  std::vector<double> boundary_values; // #V: p_i at boundary vertices (NaN = not prescribed)
};

struct RspIteration {
  int iteration = 0;            // 1-based Newton step
  double max_residual = 0;      // max |G_e| (and |A x - b|) after the step
  double grad_lagrangian = 0;   // ||grad Phi + J^T lambda + A^T mu||_inf after the step
  double kkt_residual = 0;      // ||r||_2, the merit of the step rule
  double step = 0;              // accepted step size t
  double objective = 0;         // Phi after the step
  double seconds = 0;           // wall time since the solve started
  bool merit = false;           // step from the merit line search fallback (not the authors' rule)
  double extra_proximal = 0;    // merit fallback: curvature correction delta' of delta' diag(A_i, A_i, A_f)
};

struct RspSolution {
  std::vector<double> u;        // #V log conformal factor
  std::vector<double> v;        // #V log authalic factor (corner value s_c v_i)
  std::vector<double> theta;    // #F rotation X0 -> X^theta
  std::vector<RspIteration> log;
  bool converged = false;
  int iterations = 0;
  double max_residual = 0;      // final max |G| (and linear rows)
  double grad_lagrangian = 0;   // final ||grad L||_inf
  double objective = 0;
  int num_unknowns = 0;         // 2|V| + |F|
  int num_residual_rows = 0;    // edges with an integrability row
  int num_linear_rows = 0;      // fixed theta, prescribed values, gauge
  int num_fixed_faces = 0;
  int num_pinned_odd_cones = 0; // v_i = 0 rows (RspOptions::pin_odd_cones)
  int num_free_odd_cones = 0;   // odd cones off the constraints left free because their whole ring is fixed
  bool gauge_u = false;         // constant u was fixed by a gauge (then mean_A u = 0)
  std::string linear_solver;    // backend of core::SparseSolver
  int lu_fallbacks = 0;         // Newton iterations whose LDL^T solve needed the LU fallback
  int inertia_corrections = 0;  // iterations whose Newton step failed the inertia test (RspOptions::inertia_correction)
  int saddle_steps_kept = 0;    // Newton steps that failed the inertia test but were kept (the authors' rule
                                // accepted them at once and max|G| did not grow)
  int inertia_steps = 0;        // merit steps whose proximal term had to pass the inertia test (inertia_correction
                                // after a failed test, or the inertia_fallback escalation)
  int inertia_fallback_iteration = 0;  // iteration the inertia_fallback escalation engaged (0 = never)
  int second_order_corrections = 0;  // second-order correction trials in the merit line search
  int merit_steps = 0;          // Newton steps accepted by the merit line search fallback (RSP_MATH 5.4
                                // "Alternative") after the authors' step rule stalled; 0 = authors' rule only
  double seconds = 0;
  std::string globalization;    // "authors' step rule", or the merit line search fallback with the iteration
                                // it took over, why (stalled / collapsed), its step count and the largest
                                // proximal (curvature) increase; also logged at info level
  std::string failure;          // message of the failure when converged = false (throw_on_failure off)
  // Restart policy (RspOptions::inertia_restart): 2 = the first attempt failed and the solution (log,
  // iterations, counters) is the inertia-corrected restart's; seconds covers both attempts. With
  // RspOptions::feasibility_restart, attempts - 1 earlier attempts failed and the solution is the
  // feasibility restart's (3 after both, 2 when the inertia-corrected restart was skipped).
  int attempts = 1;
  int newton_steps_not_passing_inertia = 0;  // authors'-rule Newton steps (inertia_correction off) whose inertia
                                             // test failed or was not made; 0 after a failure: no restart (it
                                             // would take the same steps)
  int first_attempt_iterations = 0;    // Newton iterations of the failed first attempt (attempts == 2)
  double first_attempt_seconds = 0;
  std::string first_attempt_failure;   // its failure message
  // Feasibility restart (RspOptions::feasibility_restart): attempts == 3 when the solution is its.
  int feasibility_steps = 0;           // Gauss-Newton steps of its projection
  double feasibility_start_residual = 0;  // max |G|, |A x - b| after the projection
  int earlier_attempts_iterations = 0; // Newton iterations of attempts 1 and 2 together (attempts == 3)
};

}  // namespace rsp::stages
