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
  // taken with the merit line search (false = the plain KKT step whatever its inertia). Off by default:
  // it makes M9 converge (29 its; the plain steps head for a saddle and the KKT matrix turns singular),
  // but the random-start spot solve then needs 127 its instead of 20.
  bool inertia_correction = false;
  double stall_step = 1e-2;
  int stall_iterations = 3;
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
  int merit_steps = 0;          // Newton steps accepted by the merit line search fallback (RSP_MATH 5.4
                                // "Alternative") after the authors' step rule stalled; 0 = authors' rule only
  double seconds = 0;
  std::string globalization;    // "authors' step rule", or the merit line search fallback with the iteration
                                // it took over, why (stalled / collapsed), its step count and the largest
                                // proximal (curvature) increase; also logged at info level
  std::string failure;          // message of the failure when converged = false (throw_on_failure off)
};

}  // namespace rsp::stages
