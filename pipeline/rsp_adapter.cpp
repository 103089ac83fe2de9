#include "pipeline/rsp_adapter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/log.h"
#include "pipeline/config.h"
#include "pipeline/feature_mesh_artifact.h"
#include "pipeline/frame_field_artifact.h"
#include "pipeline/rsp_artifact.h"
#include "stages/rsp/rsp_solver.h"

namespace rsp::pipeline {
using core::Error;
using core::ErrorCode;
using stages::RspBoundaryMode;
using stages::RspOptions;
using stages::RspPrescribedQuantity;

const OptionTable<RspOptions>& rsp_options_table() {
  static const auto table =
      OptionTable<RspOptions>("rsp")
          .enumeration<stages::RspMethod>("method", &RspOptions::method,
                                          {{"newton", stages::RspMethod::newton},
                                           {"reference_frame", stages::RspMethod::reference_frame}},
                                          "newton: the RSP solve. reference_frame: no solve (u = v = theta = 0), the "
                                          "raw feature-aligned reference frame goes to integration as it is; a "
                                          "quality baseline, not for production.")
          .number("distortion", &RspOptions::distortion,
                  "Weight of the distortion term 2[(1-w) sum A u^2 + w sum A v^2] (paper 5.1.1).", Range::at_least(0.0))
          .number("distortion_weight", &RspOptions::distortion_weight,
                  "w of the distortion term: 0 area-preserving, 0.5 isometric, 1 conformal.", Range::between(0.0, 1.0))
          .number("alignment", &RspOptions::alignment,
                  "Weight of sum A_f theta_f^2 (stay close to the reference field).", Range::at_least(0.0))
          .number("curvature", &RspOptions::curvature,
                  "Weight of sum A_f theta_f^2 + sum A (v - v0)^2 with v0 from the principal curvatures "
                  "(needs stages.frame_field.mode = curvature; paper 6.4.2).",
                  Range::at_least(0.0))
          .number("chebyshev", &RspOptions::chebyshev,
                  "Weight of the Chebyshev-net term sum A_f r_f^2 (paper 6.6).", Range::at_least(0.0))
          .number("regularizer", &RspOptions::regularizer,
                  "epsilon of eps v^T L v (corner-signed Dirichlet smoothing of v; 1e-4 suits chebyshev).",
                  Range::at_least(0.0))
          .enumeration<RspBoundaryMode>("boundary_mode", &RspOptions::boundary_mode,
                                        {{"aligned", RspBoundaryMode::aligned},
                                         {"one_sided", RspBoundaryMode::one_sided},
                                         {"prescribed", RspBoundaryMode::prescribed}},
                                        "Boundary edges: aligned (theta = 0 on their faces), one_sided (one-sided "
                                        "integrability row, theta free) or prescribed (aligned plus "
                                        "prescribed_quantity = prescribed_value at boundary vertices).")
          .enumeration<RspPrescribedQuantity>("prescribed_quantity", &RspOptions::prescribed_quantity,
                                              {{"u", RspPrescribedQuantity::u},
                                               {"v", RspPrescribedQuantity::v},
                                               {"u_minus_v", RspPrescribedQuantity::u_minus_v},
                                               {"u_plus_v", RspPrescribedQuantity::u_plus_v}},
                                              "boundary_mode prescribed: the quantity fixed at boundary vertices "
                                              "(log area, log aspect, log normal length, log tangent length).")
          .number("prescribed_value", &RspOptions::prescribed_value,
                  "boundary_mode prescribed: the constant value of prescribed_quantity.")
          .boolean("pin_odd_cones", &RspOptions::pin_odd_cones,
                   "v = 0 at odd cones (RSP_MATH 3.4 \"Optional\"): makes the solve independent of where the "
                   "corner-sign cut around each odd cone starts.")
          .number("residual_tolerance", &RspOptions::residual_tolerance,
                  "Newton converged when max|G| and the linear-row residuals are below this ...",
                  Range::greater_than(0.0))
          .number("gradient_tolerance", &RspOptions::gradient_tolerance,
                  "... and ||grad L||_inf < this * max(1, ||grad Phi||_inf).", Range::greater_than(0.0))
          .integer<int>("max_iterations", &RspOptions::max_iterations, "Newton iteration cap.",
                        Range::between(1, 100000))
          .number("proximal", &RspOptions::proximal, "delta of the proximal term delta diag(A_i, A_i, A_f).",
                  Range::at_least(0.0))
          .boolean("merit_fallback", &RspOptions::merit_fallback,
                   "When the authors' step rule stalls or collapses, switch to an l1-merit SQP line search "
                   "(RSP_MATH 5.4 \"Alternative\"); false: the authors' rule only (a collapse fails the stage).")
          .number("stall_step", &RspOptions::stall_step,
                  "merit_fallback: a step t below this counts as a slow step.", Range::open_closed(0.0, 1.0))
          .integer<int>("stall_iterations", &RspOptions::stall_iterations,
                        "merit_fallback: this many consecutive slow steps switch to the merit line search.",
                        Range::at_least(1))
          .boolean("inertia_correction", &RspOptions::inertia_correction,
                   "Test every Newton step's inertia (the Cholesky of the primal Schur complement that the solve "
                   "does anyway, at shift 0); a step that fails is replaced by one with a larger proximal term, "
                   "taken with the merit line search, unless the authors' rule accepts it at once without max|G| "
                   "growing. Off by default (a synthetic 20 deg feature wedge fails with it, plain steps: 27 its); "
                   "failed solves get it through inertia_restart (M9: 31 its, cow: 33); solves whose steps pass "
                   "take the same steps.")
          .boolean("inertia_restart", &RspOptions::inertia_restart,
                   "When a solve with inertia_correction off fails (no progress, line search collapse, "
                   "max_iterations), restart it once from the initial x with inertia_correction on; that attempt "
                   "stops after stall_stop_iterations without progress. No restart when every Newton step passed "
                   "the inertia test.")
          .boolean("early_restart", &RspOptions::early_restart,
                   "With inertia_restart: when the authors' rule of the first attempt stalls while its Newton steps "
                   "blow up (|dx| grown 3x per iteration), the first attempt stops after a third of "
                   "stall_stop_iterations without progress, so a hopeless attempt hands over to the restart early "
                   "(cow 59 -> 27 its, M9 89 -> 78). Converging solves are unchanged.")
          .boolean("feasibility_restart", &RspOptions::feasibility_restart,
                   "With inertia_restart and merit_fallback: when both attempts failed (or the restart was skipped), "
                   "a last attempt starts from the Gauss-Newton projection of the initial x onto the constraints "
                   "(minimum-norm steps), with inertia-tested merit steps as soon as the merit search stops halving "
                   "the residual (MAMBO M8 unremeshed: converges in 27 its after 37 + 51 failed ones). Converging "
                   "solves are unchanged.")
          .boolean("retry_with_sliver_flips", &RspOptions::retry_with_sliver_flips,
                   "When the solve fails, the pipeline runs features again with refine_flip_slivers = true, then "
                   "frame_field and rsp, once (the failing solves stall at near-degenerate refinement triangles: "
                   "cheburashka, M4, M5 converge in 10-12 its with the flips). The report's features record notes "
                   "the retry and the first attempt's error.")
          .number("dual_regularization", &RspOptions::dual_regularization,
                  "tau of a dual regularization -dc I of every KKT step (dc = tau min(1, ||r||) mean ||B_r||^2 / "
                  "max H_ii; bounded steps where the linearized rows are nearly dependent); 0: off (the exact "
                  "steps).",
                  Range::at_least(0.0))
          .number("restart_dual_regularization", &RspOptions::restart_dual_regularization,
                  "dual_regularization of the inertia restart; above 0 it also restarts when every step of the "
                  "failed attempt passed the inertia test. 0: off.",
                  Range::at_least(0.0))
          .boolean("inertia_fallback", &RspOptions::inertia_fallback,
                   "When the merit line search stalls or collapses too, every later merit step must also pass the "
                   "inertia test (proximal term increased until it does).")
          .boolean("second_order_correction", &RspOptions::second_order_correction,
                   "Merit line search: retry a rejected full step with a second-order correction towards G = 0 "
                   "(one extra KKT solve).")
          .boolean("full_dual_step", &RspOptions::full_dual_step,
                   "Merit steps update the multipliers by the full Newton step (kept only if that lowers the KKT "
                   "residual); false: t times the step, like the authors' rule.")
          .integer<int>("stall_stop_iterations", &RspOptions::stall_stop_iterations,
                        "Once every fallback is engaged, stop with a stage error when the KKT residual has not "
                        "halved over this many iterations (0: run to max_iterations).",
                        Range::at_least(0))
          .boolean("step_expansion", &RspOptions::step_expansion,
                   "Authors' step rule: double the step while the longer step passes the same test. Off by "
                   "default; measured: about half the iterations on spot, M1, M2, bunny, armadillo_50k, but M6 "
                   "stalls at max|G| 4e-3.")
          .boolean("verbose", &RspOptions::verbose, "The solver prints one line per Newton iteration on stderr.");
  return table;
}

namespace {

std::string describe_rsp(const Json& s) {
  if (s.value("method", std::string()) == "reference_frame") return "no solve (method reference_frame): u = v = theta = 0";
  if (!s.contains("iterations")) return "";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "converged in %d Newton iteration(s), max|G| %.2e, |grad L| %.2e, Phi %.6g; %d unknowns, %d "
                "integrability rows, %d fixed faces, %s",
                s.value("iterations", 0), s.value("max_residual", 0.0), s.value("grad_lagrangian", 0.0),
                s.value("objective", 0.0), s.value("num_unknowns", 0), s.value("num_residual_rows", 0),
                s.value("num_fixed_faces", 0), s.value("linear_solver", std::string()).c_str());
  return buf;
}

std::pair<double, double> min_max(const std::vector<double>& v) {
  if (v.empty()) return {0.0, 0.0};
  auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return {*lo, *hi};
}

}  // namespace

void register_rsp_stage(StageRegistry& registry) {
  registry.add_codec(rsp_artifact_codec());
  StageDef s;
  s.name = "rsp";
  s.version = 6;  // 6: feasibility restart (a third attempt); 5: zero-start factorization retried with a larger dual regularization (KktSolver), one KKT solver per solve; 4: early hand-over to the restart on blown-up steps, dual regularization option; 2: inertia fallback of the merit search, second-order correction, full dual step, early stop;
                  // 3: inertia-corrected restart of failed solves
  s.options = &rsp_options_table();
  s.inputs = {"features", "frame_field"};
  s.output = kRspArtifactType;
  s.doc = "Integrable rectangular frame: u, v per vertex and theta per face by Newton on the KKT system "
          "(paper 4.1, 5.1).";
  s.run = [](StageContext& ctx) -> ArtifactPtr {
    const RspOptions options = rsp_options_table().to_struct(ctx.options);
    const auto& fm = artifact_value<FeatureMeshArtifact>(ctx.inputs.at(0), "features").features;
    const auto& field = artifact_value<FrameFieldArtifact>(ctx.inputs.at(1), "frame_field").field;
    stages::RspTargets targets;
    targets.aspect = field.vertex_curvature_aspect;  // filled in frame_field mode curvature only
    if (options.curvature > 0 && targets.aspect.empty()) {
      throw Error(ErrorCode::bad_config,
                  "stages.rsp.curvature > 0 needs the curvature aspect target: set stages.frame_field.mode to "
                  "\"curvature\"");
    }
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
    if (options.method == stages::RspMethod::reference_frame) {
      RspArtifact out;
      out.solution.u.assign(fm.mesh.num_vertices(), 0.0);
      out.solution.v.assign(fm.mesh.num_vertices(), 0.0);
      out.solution.theta.assign(fm.mesh.num_faces(), 0.0);
      out.solution.num_unknowns = 2 * fm.mesh.num_vertices() + fm.mesh.num_faces();
      out.solution.linear_solver = "none";
      ctx.summary = {{"method", "reference_frame"}, {"converged", false}, {"iterations", 0}};
      return make_artifact(std::move(out));
    }
    RspArtifact out{stages::solve_rsp(topo, geom, field, fm.edge_constrained, options, targets)};
    const stages::RspSolution& r = out.solution;
    if (!r.converged) {  // solve_rsp throws on failure; guard the contract anyway
      char buf[200];
      std::snprintf(buf, sizeof buf, "rsp: not converged after %d Newton iterations (max|G| %.3e, |grad L| %.3e)",
                    r.iterations, r.max_residual, r.grad_lagrangian);
      throw Error(ErrorCode::stage_failed, buf);
    }
    if (core::log_enabled(core::LogLevel::debug)) {
      for (const auto& it : r.log) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "rsp: it %3d  max|G| %.3e  |grad L| %.3e  step %.3g  Phi %.8g  %.3f s",
                      it.iteration, it.max_residual, it.grad_lagrangian, it.step, it.objective, it.seconds);
        core::log_debug(buf);
      }
    }
    const auto [u_min, u_max] = min_max(r.u);
    const auto [v_min, v_max] = min_max(r.v);
    double theta_max = 0.0;
    for (double t : r.theta) theta_max = std::max(theta_max, std::abs(t));
    ctx.summary = {{"converged", r.converged},
                   {"iterations", r.iterations},
                   {"max_residual", r.max_residual},
                   {"grad_lagrangian", r.grad_lagrangian},
                   {"objective", r.objective},
                   {"num_unknowns", r.num_unknowns},
                   {"num_residual_rows", r.num_residual_rows},
                   {"num_linear_rows", r.num_linear_rows},
                   {"num_fixed_faces", r.num_fixed_faces},
                   {"num_pinned_odd_cones", r.num_pinned_odd_cones},
                   {"gauge_u", r.gauge_u},
                   {"linear_solver", r.linear_solver},
                   {"lu_fallbacks", r.lu_fallbacks},
                   {"merit_steps", r.merit_steps},
                   {"globalization", r.globalization},
                   {"attempts", r.attempts},
                   {"first_attempt_iterations", r.first_attempt_iterations},
                   {"feasibility_steps", r.feasibility_steps},
                   {"earlier_attempts_iterations", r.earlier_attempts_iterations},
                   {"newton_steps_not_passing_inertia", r.newton_steps_not_passing_inertia},
                   {"inertia_corrections", r.inertia_corrections},
                   {"saddle_steps_kept", r.saddle_steps_kept},
                   {"inertia_steps", r.inertia_steps},
                   {"inertia_fallback_iteration", r.inertia_fallback_iteration},
                   {"second_order_corrections", r.second_order_corrections},
                   {"solve_seconds", r.seconds},
                   {"curvature_target", !targets.aspect.empty()},
                   {"u_range", {u_min, u_max}},
                   {"v_range", {v_min, v_max}},
                   {"max_abs_theta", theta_max},
                   {"log", rsp_log_json(r.log)}};
    return make_artifact(std::move(out));
  };
  s.describe = describe_rsp;
  registry.add_stage(std::move(s));
}

}  // namespace rsp::pipeline
