// Exact elimination of sparse linear equality constraints (QUANTIZE_EXTRACT 4.4, option 2).
// Every variable is either free or an affine combination of free variables; adding a row
//   sum_k c_k x_{i_k} = d
// substitutes the variables already eliminated, then eliminates one remaining variable of the row.
// Afterwards x = T y + x0 with y the free variables (ascending variable id), so a quadratic
// energy can be minimized in y without Lagrange multipliers (SPD reduced system).
//
// Exactness: with integer-valued coefficients (seams: 0 / +-1 rotation entries, alignment and
// "fix to value" rows) pivots are chosen among coefficients +-1, so the substituted expressions stay
// integer and cancellations along seam chains are exact (no fill-in growth along an arc).
// A row that reduces to 0 = r is redundant when |r| <= tolerance * scale, otherwise inconsistent;
// inconsistent rows are reported with their tag and the tags of the rows they were combined with.
// Reused by quantization: fix_variable() is "round this variable", is_free()/value queries tell
// what is already determined.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <utility>
#include <vector>

namespace rsp::core {

struct ReducerOptions {
  double tolerance = 1e-12;     // relative: |residual| <= tolerance * max(1, |d|, sum |c_k x|) is 0
  double drop_tolerance = 0.0;  // coefficients with |c| <= drop_tolerance vanish (0: exact zeros only)
  // Treat pivots +-2^k like +-1 (division by a power of two is exact in binary floating point).
  // Off by default: quantization wants integer expressions (unit pivots only).
  bool power_of_two_pivots = false;
};

// Fill bound of try_add_equality: the row is deferred (not eliminated) when the new expression
// would have more than max_terms terms or substituting it would add more than max_fill terms to
// the expressions that use the pivot.
struct FillLimit {
  int max_terms = 16;
  long max_fill = 4096;
};

enum class RowStatus { eliminated, redundant, inconsistent, deferred };

struct RowResult {
  RowStatus status = RowStatus::eliminated;
  int eliminated_variable = -1;      // the variable made dependent (status == eliminated)
  double residual = 0.0;             // 0 = residual left when the row reduced to a constant
  std::vector<int> conflicting_tags; // inconsistent: tags of the rows whose pivots this row used
};

class VariableReducer {
 public:
  using Term = std::pair<int, double>;  // (variable id, coefficient)

  explicit VariableReducer(int num_variables, ReducerOptions options = {});

  int num_variables() const { return static_cast<int>(expr_.size()); }
  int num_free() const { return num_free_; }
  int num_rows_added() const { return rows_added_; }
  int num_redundant() const { return redundant_; }
  int num_inconsistent() const { return static_cast<int>(inconsistent_tags_.size()); }
  // Tags of all inconsistent rows added so far (in order).
  const std::vector<int>& inconsistent_tags() const { return inconsistent_tags_; }

  // Larger priority = eliminated later (kept free if possible). Default 0. Set before adding rows.
  void set_priority(int variable, int priority);
  bool is_free(int variable) const { return !eliminated_[variable]; }

  // Adds sum c_k x_k = rhs. Duplicate variable ids are summed. `tag` identifies the row in reports
  // (e.g. an edge id). Never throws for inconsistency: check the status (or use require_*).
  RowResult add_equality(const std::vector<Term>& terms, double rhs, int tag = -1);
  // x_variable = value.
  RowResult fix_variable(int variable, double value, int tag = -1);
  // Like add_equality, but leaves the reducer unchanged and returns RowStatus::deferred when the
  // elimination would exceed `limit` (the caller enforces such rows otherwise, e.g. in a KKT
  // system on the free variables). Redundant / inconsistent rows are reported as by add_equality.
  // Why: eliminating "global" rows (e.g. translation closures around a cut tree) fills the
  // expressions with terms from all over the mesh.
  RowResult try_add_equality(const std::vector<Term>& terms, double rhs, int tag, const FillLimit& limit);
  // The row with every eliminated variable substituted: sum terms (free variables only, sorted) =
  // *reduced_rhs. Does not change the reducer.
  std::vector<Term> reduce(const std::vector<Term>& terms, double rhs, double* reduced_rhs) const;

  // Current affine expression of a variable in free variables: x = sum terms + constant.
  std::vector<Term> expression(int variable, double* constant) const;
  // True when the variable is fully determined (expression is a constant).
  bool is_determined(int variable) const;

  // T: #variables by #free, x0: #variables. Column j of T is the j-th free variable (free_variables()).
  std::vector<int> free_variables() const;
  void build(Eigen::SparseMatrix<double>& t, Eigen::VectorXd& x0) const;
  // x = T y + x0 for y ordered like free_variables().
  Eigen::VectorXd expand(const Eigen::VectorXd& y) const;

 private:
  struct Expr {
    std::vector<Term> terms;  // sorted by variable id, only free variables, no zeros
    double constant = 0.0;
    int tag = -1;             // tag of the row that eliminated this variable
  };
  void substitute_into_users(int pivot);
  int choose_pivot(const std::vector<Term>& row) const;
  bool exact_pivot(double c) const;
  // Substitution of a normalized row; fills conflicting tags, scale.
  std::vector<Term> reduce_row(const std::vector<Term>& terms_in, double rhs, double* d, double* scale,
                               std::vector<int>* tags) const;
  RowResult finish_constant_row(double d, double scale, int tag, RowResult result);
  void eliminate(const std::vector<Term>& row, int k, double d, int tag);

  ReducerOptions options_;
  std::vector<Expr> expr_;                // per variable; meaningful when eliminated_
  std::vector<char> eliminated_;
  std::vector<int> priority_;
  std::vector<std::vector<int>> users_;   // free var -> eliminated vars whose expression may use it
  std::vector<int> inconsistent_tags_;
  int num_free_ = 0;
  int rows_added_ = 0;
  int redundant_ = 0;
};

// Combines sorted term lists: a + s * b (zeros dropped when |c| <= drop).
std::vector<VariableReducer::Term> axpy_terms(const std::vector<VariableReducer::Term>& a, double s,
                                              const std::vector<VariableReducer::Term>& b,
                                              double drop = 0.0);

}  // namespace rsp::core
