// Local repair of a greedy rounding (issue 5; in the spirit of Coudert-Osmont et al. 2024, the
// improvement step of QUANTIZE_EXTRACT.md 3.5 / 6.3): when the map solved with all integers fixed
// still has non-positive faces, re-round the integers that constrain the vertices around those faces
// (cone coordinates, feature iso-values, cut translations) jointly, by +-1 / +-2 unit moves, instead
// of growing the global scale. Every committed integer row becomes a parameter z_r of one affine
// space x = T_y y + T_z z + x0; the energy minimizer responds linearly to z (one factorization, one
// back-substitution per candidate row), so moves are scored exactly on the least-squares map.
// A move is only taken when every integer functional stays integral (cut translations determined by
// cones may carry half-integer coefficients) and it lowers (#non-positive faces, sum of negative
// doubled areas) lexicographically. The caller re-solves with the new values and checks validity.
#pragma once
#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/sparse_solver.h"
#include "core/variable_reducer.h"

namespace rsp::quantize {

struct LocalRepairOptions {
  int rings = 3;             // candidate rows: those constraining vertices within this many vertex rings
                             // of a non-positive face
  int max_rounds = 40;       // moves applied at most
  int max_candidates = 48;   // candidate rows per round (nearest rings first)
  int pair_candidates = 8;   // the best single moves of a round are also tried in pairs
  int max_uphill = 6;        // tabu search: non-improving moves in a row allowed at a local minimum
  int tabu_rounds = 4;       // a moved row is not moved again for this many rounds
  double integer_tolerance = 1e-6;
};

struct LocalRepairProblem {
  using Term = core::VariableReducer::Term;
  int num_variables = 0;  // x: 2 per disk vertex (var = 2 dv + k)
  std::function<void(core::VariableReducer&)> add_map_constraints;  // seam + alignment rows (ids < n)
  std::vector<std::vector<Term>> rows;   // committed integer rows in commit order (each eliminated)
  std::vector<double> values;            // their integer values
  std::vector<std::vector<Term>> integers;  // every integer functional (must stay integral)
  const core::SparseMatrix* a = nullptr;    // energy x^T A x - 2 b^T x (n x n)
  const Eigen::VectorXd* b = nullptr;
  std::vector<std::array<int, 3>> face_disk_vertex;  // per face: disk vertex of each corner
  std::vector<std::array<int, 3>> face_mesh_vertex;  // per face: mesh vertex of each corner (locality)
  std::vector<char> face_collinear_ok;  // per face: a zero-area face with distinct corners is accepted
};

struct LocalRepairResult {
  std::vector<double> values;  // new row values (== input values when nothing was improved)
  bool changed = false;
  int bad_before = 0, bad_after = 0;  // non-positive faces of the least-squares map
  int moves = 0;  // sum of |value change| over the rows of the returned state
  int evaluations = 0, candidate_rows = 0;
  double seconds = 0.0;
  std::string summary() const;
};

// Non-positive faces of x (exact orient2d; accepted collinear faces excluded) and the sum of the
// negative doubled areas.
int count_non_positive(const LocalRepairProblem& p, const Eigen::VectorXd& x, double* negative_area = nullptr);

LocalRepairResult local_repair(const LocalRepairProblem& p, const LocalRepairOptions& options = {});

}  // namespace rsp::quantize
