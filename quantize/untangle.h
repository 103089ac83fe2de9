// Fold-over-free untangler in reduced (constrained) variables (QUANTIZE_EXTRACT.md 6.4, 7 level 1-2;
// Garanzha, Kaporin, Kudryavtseva, Protais, Ray, Sokolov 2021, "Foldover-free maps in 50 lines of
// code"). The map is x = T y + x0 (core::VariableReducer::build), so every linear constraint the
// reducer holds (seams, alignment, fixed integers) stays exact while y moves.
#pragma once
#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <array>
#include <string>
#include <vector>

namespace rsp::quantize {

// Triangles over 2D points: point p has coordinates x[2p], x[2p+1].
struct UntangleMesh {
  std::vector<std::array<int, 3>> faces;
  std::vector<Eigen::Matrix2d> ref_inverse;  // per face: inverse of the reference edge matrix [r1-r0, r2-r0]
  std::vector<double> ref_area;              // per face: reference area (energy weight), > 0
  int num_points = 0;
  // Optional angle-sum guard (angle_sums.h): corner 3f+c belongs to vertex corner_vertex[3f+c], whose
  // uv angle sum must end at vertex_expected_sum[v]. A pass that leaves more fold-free vertices with a
  // wrong sum than it started with (the untangler moved a 2 pi winding between vertices) is undone.
  std::vector<int> corner_vertex;
  std::vector<double> vertex_expected_sum;
};

// Reference = the given positive triangles; non-positive or degenerate ones get an equilateral-ish
// fallback: `fallback` triangle (e.g. the 3D shape) if given and positive, else a right isosceles
// triangle, scaled to the mean reference area.
UntangleMesh make_untangle_mesh(const std::vector<std::array<int, 3>>& faces, int num_points,
                                const std::vector<std::array<Eigen::Vector2d, 3>>& reference,
                                const std::vector<std::array<Eigen::Vector2d, 3>>* fallback = nullptr);

struct UntangleOptions {
  double theta = 1.0 / 128.0;   // weight of the area term (Garanzha et al. 2021: (1-theta) shape + theta area)
  int max_outer_iterations = 25;  // epsilon updates per run
  int max_lbfgs_iterations = 200; // per outer iteration
  int lbfgs_history = 10;
  bool newton = false;            // projected Newton instead of L-BFGS per outer iteration (slower here)
  int max_newton_iterations = 30; // per outer iteration
  int max_stalled_iterations = 3;  // stop a pass after this many epsilon updates without progress
  double stop_relative_energy = 1e-5;  // stop when untangled and the energy decreases less than this
  std::vector<int> rings = {2, 4, 8};  // local passes: k-rings of the folded faces, then global
  bool global_pass = true;
  bool harmonic_restart = true;    // a pass that leaves folds or moves a winding is rerun from a Tutte
                                   // re-embedding of its region (uniform weights, rest fixed)
  int max_winding_retries = 4;     // angle-sum guard: reruns of a pass with the over-wound vertices pinned
};

struct UntanglePass {
  std::string region;           // "ring 2", ..., "global"
  int free_variables = 0;       // reduced variables that moved
  int active_faces = 0;         // faces whose energy was evaluated
  int flips_after = 0;
  int wrong_angle_sums_after = 0;  // fold-free vertices whose angle sum is off (guard only)
  bool undone = false;             // the pass added folds or wrong angle sums and was undone
  int winding_retries = 0;         // reruns with over-wound vertices pinned (angle-sum guard)
  bool harmonic_restart = false;   // the kept result started from a Tutte re-embedding of the region
  int outer_iterations = 0;
  int lbfgs_iterations = 0;
};

struct UntangleReport {
  int flips_before = 0;  // exact orient2d <= 0
  int flips_after = 0;
  int stuck_faces = 0;   // non-positive faces all of whose points are fully determined (no freedom)
  int locked_faces = 0;  // non-positive faces no move of their own variables makes positive (incl. stuck)
  int wrong_angle_sums_before = 0, wrong_angle_sums_after = 0;  // guard: fold-free vertices off their sum
  double min_det_before = 0.0, min_det_after = 0.0;  // min det J (reference-normalized)
  std::vector<UntanglePass> passes;
  double seconds = 0.0;
  std::string summary() const;
};

// Exact non-positive faces of the points x.
std::vector<int> non_positive_faces(const UntangleMesh& mesh, const Eigen::VectorXd& x);

// Minimizes the fold-over-free energy over y (x = t y + x0), first on the k-rings of the folded
// faces, then globally, until every face is strictly positive (exact orient2d) or all passes are
// spent. y is updated in place; returns the report (x = t y + x0 afterwards).
UntangleReport untangle(const UntangleMesh& mesh, const Eigen::SparseMatrix<double>& t, const Eigen::VectorXd& x0,
                        Eigen::VectorXd& y, const UntangleOptions& options = {});

}  // namespace rsp::quantize
