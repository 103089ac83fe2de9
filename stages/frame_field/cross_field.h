// Smoothest cross field on faces (Knoppel et al. 2013, "Globally optimal direction fields"):
// the field is encoded by z_f = exp(4 i xi_f) in each face basis; the energy is
//   E(z) = sum over interior edges e of w_e |z_f1 - exp(4 i T_e) z_f0|^2,
// with T_e = Geometry::edge_transport (f0 -> f1) and w_e = 3 l_e^2 / (2 (A_f0 + A_f1)) (edge
// length over centroid distance, always positive), mass M = diag(A_f).
// Without constraints z is the smallest eigenvector of A z = lambda M z (inverse power iteration
// with one SPD factorization); with constraints (faces next to a constrained edge get z_f =
// exp(4 i beta_h) of that edge) the free faces solve A_ff z_f = -A_fc z_c. Complex numbers are
// 2x2 real blocks. Optional heat-flow steps (M + t A) z' = M z, normalized (paper 6.1.1).
#pragma once
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"

namespace rsp::stages {

struct CrossFieldOptions {
  int max_power_iterations = 30;    // inverse power iterations (unconstrained case); more do not
                                    // lower the unit-field energy (armadillo: 5 -> 200 its, +-3 %)
  double power_tolerance = 1e-6;    // stop when the Rayleigh quotient changes less (relative)
  int smoothing_steps = 0;          // heat-flow / Ginzburg-Landau normalisation steps after the solve
  double smoothing_time = 1e-3;     // diffusion time of one step, relative to the total area
  unsigned random_seed = 1;         // start vector of the power iteration (deterministic)
  double wedge_turn_angle_deg = 45.0;  // sectors narrower than this between constrained edges get a
                                    // prescribed quarter turn (wedge_turns.h); <= 0 disables
  std::vector<double> prescribed;   // empty or #F: extra fixed crosses (face-basis angle, NaN = free),
                                    // used where no alignment target exists (sector turns)
};

struct CrossFieldReport {
  int num_fixed_faces = 0;          // faces aligned to a constrained edge
  int num_conflicting_faces = 0;    // faces with 2+ constrained edges (aligned to the first only)
  int num_wedge_faces = 0;          // inner faces of narrow sectors with a prescribed cross
  int num_narrow_sectors = 0;       // sectors between constrained edges narrower than the threshold
  int num_turned_sectors = 0;       // of those, turned by a quarter (>= 3 faces in the sector)
  int first_untreated_wedge_vertex = -1;  // a narrow sector with too few faces to turn
  int power_iterations = 0;         // 0 when constraints exist (linear solve instead)
  double eigenvalue = 0.0;          // Rayleigh quotient z*Az / z*Mz of the solution (before normalisation)
  double energy = 0.0;              // cross_field_energy of the final unit field
  std::string solver_backend;
};

// Returns xi_f (#F), the angle of one cross direction in each face basis.
// edge_constrained: #E or empty. Throws Error(stage_failed) if a factorization fails.
std::vector<double> smoothest_cross_field(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                          const std::vector<char>& edge_constrained,
                                          const CrossFieldOptions& options = {},
                                          CrossFieldReport* report = nullptr);

// Heat-flow / Ginzburg-Landau steps (paper 6.1.1) applied to a given field xi (#F): per step
// (M + t A) z' = M z/|z| with faces next to a constrained edge kept fixed; t = smoothing_time * area.
std::vector<double> smooth_cross_field(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                       const std::vector<char>& edge_constrained, const std::vector<double>& xi,
                                       int steps, double smoothing_time, double wedge_turn_angle_deg = 45.0);

// E of the unit field z_f = exp(4 i xi_f) (the energy above; 0 for a parallel field).
double cross_field_energy(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                          const std::vector<double>& face_cross_angle);

// Direction (face-basis angle) each face is aligned to: beta_h of its first constrained halfedge,
// the prescribed cross of an inner face of a narrow sector (wedge_turns.h), or NaN for free faces.
// Used for alignment constraints and checks.
std::vector<double> face_alignment_angles(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                          const std::vector<char>& edge_constrained,
                                          int* num_conflicting_faces = nullptr, double wedge_turn_angle_deg = 45.0,
                                          CrossFieldReport* wedge_report = nullptr);

// Largest |angle between a fixed face's cross and its constrained edge(s)| (radians, mod pi/2).
double max_alignment_error(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                           const std::vector<char>& edge_constrained,
                           const std::vector<double>& face_cross_angle);

}  // namespace rsp::stages
