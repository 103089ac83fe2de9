// Stage `rsp`: the integrable rectangular frame solve (paper 4.1, 5.1; RSP_MATH 3-5).
//   min Phi(u, v, theta)  s.t.  G_e(u, v, theta) = 0 on every free edge,  A x = b (fixed theta,
//   prescribed boundary values, gauge), by Newton on the KKT system with the exact Lagrangian
//   Hessian, a proximal term and the authors' adaptive step rule (RSP_MATH 5.4).
// Inputs: mesh topology and geometry (normalized to total area 1), the BFS-labelled reference frame
// (stages/frame_field), edge_constrained (#E, feature and boundary edges; may be empty = none).
// Output: u, v per vertex, theta per face and the iteration log.
// Failure (line search collapse, no convergence within max_iterations, no progress over
// RspOptions::stall_stop_iterations once every fallback is engaged, singular KKT, more rows than
// unknowns) throws core::Error(stage_failed) whose message carries the last residuals and the worst row.
// A failed solve is first restarted once with RspOptions::inertia_correction (RspOptions::inertia_restart).
#pragma once
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/frame_field/frame_field.h"
#include "stages/rsp/rsp_options.h"

namespace rsp::stages {

RspSolution solve_rsp(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                      const std::vector<char>& edge_constrained, const RspOptions& options);

// Same, with per-element targets (aspect target of the curvature objective, per-vertex boundary values)
// and an optional initial guess x0 = [u; v; theta] (empty = zero start, RSP_MATH 5.5).
RspSolution solve_rsp(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                      const std::vector<char>& edge_constrained, const RspOptions& options,
                      const RspTargets& targets, const std::vector<double>& initial_guess = {});

// Edges that get an integrability row for these options (RSP_MATH 3.3): interior edges that are not
// constrained, plus every boundary edge in one_sided mode.
std::vector<int> rsp_residual_edges(const core::HalfedgeMesh& topo, const std::vector<char>& edge_constrained,
                                    RspBoundaryMode mode);
// Faces whose theta is fixed to 0: faces next to an aligned constrained edge.
std::vector<char> rsp_fixed_faces(const core::HalfedgeMesh& topo, const std::vector<char>& edge_constrained,
                                  RspBoundaryMode mode);

}  // namespace rsp::stages
