#include "core/variable_reducer.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace rsp::core {

using Term = VariableReducer::Term;

std::vector<Term> axpy_terms(const std::vector<Term>& a, double s, const std::vector<Term>& b,
                             double drop) {
  std::vector<Term> out;
  out.reserve(a.size() + b.size());
  size_t i = 0, j = 0;
  auto push = [&](int var, double c) {
    if (std::abs(c) > drop) out.emplace_back(var, c);
  };
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i].first < b[j].first)) {
      push(a[i].first, a[i].second);
      ++i;
    } else if (i == a.size() || b[j].first < a[i].first) {
      push(b[j].first, s * b[j].second);
      ++j;
    } else {
      push(a[i].first, a[i].second + s * b[j].second);
      ++i;
      ++j;
    }
  }
  return out;
}

VariableReducer::VariableReducer(int num_variables, ReducerOptions options)
    : options_(options),
      expr_(num_variables),
      eliminated_(num_variables, 0),
      priority_(num_variables, 0),
      users_(num_variables),
      num_free_(num_variables) {
  if (num_variables < 0) throw Error(ErrorCode::internal, "VariableReducer: negative variable count");
}

void VariableReducer::set_priority(int variable, int priority) {
  RSP_ASSERT(variable >= 0 && variable < num_variables(), "variable " << variable);
  priority_[variable] = priority;
}

bool VariableReducer::exact_pivot(double c) const {
  const double a = std::abs(c);
  if (a == 1.0) return true;
  if (!options_.power_of_two_pivots) return false;
  int exp = 0;
  return std::frexp(a, &exp) == 0.5;
}

int VariableReducer::choose_pivot(const std::vector<Term>& row) const {
  // Prefer unit coefficients (exact integer arithmetic; with power_of_two_pivots also +-2^k), then
  // low priority, then few users, then the largest id (deterministic). Without an exact
  // coefficient: the largest |c|.
  int best = -1;
  auto key_better = [&](const Term& a, const Term& b) {
    const bool ua = exact_pivot(a.second), ub = exact_pivot(b.second);
    if (ua != ub) return ua;
    if (priority_[a.first] != priority_[b.first]) return priority_[a.first] < priority_[b.first];
    if (!ua && std::abs(a.second) != std::abs(b.second)) return std::abs(a.second) > std::abs(b.second);
    if (users_[a.first].size() != users_[b.first].size())
      return users_[a.first].size() < users_[b.first].size();
    return a.first > b.first;
  };
  for (size_t k = 0; k < row.size(); ++k)
    if (best < 0 || key_better(row[k], row[best])) best = static_cast<int>(k);
  return best;
}

std::vector<Term> VariableReducer::reduce_row(const std::vector<Term>& terms_in, double rhs, double* d_out,
                                              double* scale_out, std::vector<int>* tags) const {
  std::vector<Term> terms = terms_in;
  for (const Term& t : terms)
    RSP_ASSERT(t.first >= 0 && t.first < num_variables(), "variable id " << t.first << " out of range");
  std::sort(terms.begin(), terms.end(), [](const Term& a, const Term& b) { return a.first < b.first; });
  std::vector<Term> row, free_part;
  double d = rhs, scale = std::max(1.0, std::abs(rhs));
  for (size_t k = 0; k < terms.size();) {
    const int var = terms[k].first;
    double c = 0.0;
    for (; k < terms.size() && terms[k].first == var; ++k) c += terms[k].second;
    if (std::abs(c) <= options_.drop_tolerance) continue;
    if (!eliminated_[var]) {
      free_part.emplace_back(var, c);
    } else {
      const Expr& e = expr_[var];
      row = axpy_terms(row, c, e.terms, options_.drop_tolerance);
      d -= c * e.constant;
      scale = std::max(scale, std::abs(c * e.constant));
      if (tags && e.tag >= 0) tags->push_back(e.tag);
    }
  }
  row = axpy_terms(row, 1.0, free_part, options_.drop_tolerance);
  for (const Term& t : row) scale = std::max(scale, std::abs(t.second));
  *d_out = d;
  if (scale_out) *scale_out = scale;
  return row;
}

RowResult VariableReducer::finish_constant_row(double d, double scale, int tag, RowResult result) {
  result.residual = d;
  std::sort(result.conflicting_tags.begin(), result.conflicting_tags.end());
  result.conflicting_tags.erase(std::unique(result.conflicting_tags.begin(), result.conflicting_tags.end()),
                                result.conflicting_tags.end());
  if (std::abs(d) <= options_.tolerance * scale) {
    result.status = RowStatus::redundant;
    result.conflicting_tags.clear();
    ++redundant_;
  } else {
    result.status = RowStatus::inconsistent;
    inconsistent_tags_.push_back(tag);
  }
  return result;
}

void VariableReducer::eliminate(const std::vector<Term>& row, int k, double d, int tag) {
  const int p = row[k].first;
  const double cp = row[k].second;
  Expr e;
  e.tag = tag;
  e.constant = d / cp;
  e.terms.reserve(row.size() - 1);
  for (const Term& t : row)
    if (t.first != p) e.terms.emplace_back(t.first, -t.second / cp);
  expr_[p] = std::move(e);
  eliminated_[p] = 1;
  --num_free_;
  substitute_into_users(p);
  for (const Term& t : expr_[p].terms) users_[t.first].push_back(p);
}

RowResult VariableReducer::add_equality(const std::vector<Term>& terms_in, double rhs, int tag) {
  ++rows_added_;
  RowResult result;
  double d = 0, scale = 1;
  const std::vector<Term> row = reduce_row(terms_in, rhs, &d, &scale, &result.conflicting_tags);
  if (row.empty()) return finish_constant_row(d, scale, tag, std::move(result));
  result.conflicting_tags.clear();
  const int k = choose_pivot(row);
  result.status = RowStatus::eliminated;
  result.eliminated_variable = row[k].first;
  eliminate(row, k, d, tag);
  return result;
}

RowResult VariableReducer::try_add_equality(const std::vector<Term>& terms_in, double rhs, int tag,
                                            const FillLimit& limit) {
  RowResult result;
  double d = 0, scale = 1;
  const std::vector<Term> row = reduce_row(terms_in, rhs, &d, &scale, &result.conflicting_tags);
  if (row.empty()) {
    ++rows_added_;
    return finish_constant_row(d, scale, tag, std::move(result));
  }
  result.conflicting_tags.clear();
  const int k = choose_pivot(row);
  const long new_terms = static_cast<long>(row.size()) - 1;
  // users_ may hold stale or duplicate entries: an upper bound of the substitution fill.
  const long fill = new_terms * static_cast<long>(users_[row[k].first].size());
  if (new_terms > limit.max_terms || fill > limit.max_fill) {
    result.status = RowStatus::deferred;
    return result;
  }
  ++rows_added_;
  result.status = RowStatus::eliminated;
  result.eliminated_variable = row[k].first;
  eliminate(row, k, d, tag);
  return result;
}

std::vector<Term> VariableReducer::reduce(const std::vector<Term>& terms, double rhs, double* reduced_rhs) const {
  double d = 0;
  std::vector<Term> row = reduce_row(terms, rhs, &d, nullptr, nullptr);
  if (reduced_rhs) *reduced_rhs = d;
  return row;
}

void VariableReducer::substitute_into_users(int p) {
  std::vector<int> users;
  users.swap(users_[p]);
  std::sort(users.begin(), users.end());
  users.erase(std::unique(users.begin(), users.end()), users.end());
  const Expr& ep = expr_[p];
  for (int q : users) {
    if (q == p || !eliminated_[q]) continue;
    Expr& eq = expr_[q];
    auto it = std::lower_bound(eq.terms.begin(), eq.terms.end(), Term(p, 0.0),
                               [](const Term& a, const Term& b) { return a.first < b.first; });
    if (it == eq.terms.end() || it->first != p) continue;  // stale user entry
    const double c = it->second;
    eq.terms.erase(it);
    eq.terms = axpy_terms(eq.terms, c, ep.terms, options_.drop_tolerance);
    eq.constant += c * ep.constant;
    for (const Term& t : ep.terms) users_[t.first].push_back(q);
  }
}

RowResult VariableReducer::fix_variable(int variable, double value, int tag) {
  return add_equality({{variable, 1.0}}, value, tag);
}

std::vector<Term> VariableReducer::expression(int variable, double* constant) const {
  RSP_ASSERT(variable >= 0 && variable < num_variables(), "variable " << variable);
  if (!eliminated_[variable]) {
    if (constant) *constant = 0.0;
    return {{variable, 1.0}};
  }
  if (constant) *constant = expr_[variable].constant;
  return expr_[variable].terms;
}

bool VariableReducer::is_determined(int variable) const {
  return eliminated_[variable] && expr_[variable].terms.empty();
}

std::vector<int> VariableReducer::free_variables() const {
  std::vector<int> out;
  out.reserve(num_free_);
  for (int i = 0; i < num_variables(); ++i)
    if (!eliminated_[i]) out.push_back(i);
  return out;
}

void VariableReducer::build(Eigen::SparseMatrix<double>& t, Eigen::VectorXd& x0) const {
  const int n = num_variables();
  std::vector<int> column(n, -1);
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (!eliminated_[i]) column[i] = m++;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(n);
  x0 = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    if (!eliminated_[i]) {
      trip.emplace_back(i, column[i], 1.0);
      continue;
    }
    x0[i] = expr_[i].constant;
    for (const Term& term : expr_[i].terms) {
      RSP_ASSERT(column[term.first] >= 0, "expression of " << i << " uses eliminated " << term.first);
      trip.emplace_back(i, column[term.first], term.second);
    }
  }
  t.resize(n, m);
  t.setFromTriplets(trip.begin(), trip.end());
}

Eigen::VectorXd VariableReducer::expand(const Eigen::VectorXd& y) const {
  const int n = num_variables();
  RSP_ASSERT(y.size() == num_free_, "expand: y has " << y.size() << " entries, " << num_free_ << " free");
  std::vector<int> column(n, -1);
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (!eliminated_[i]) column[i] = m++;
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) {
    if (!eliminated_[i]) {
      x[i] = y[column[i]];
      continue;
    }
    double s = expr_[i].constant;
    for (const Term& term : expr_[i].terms) s += term.second * y[column[term.first]];
    x[i] = s;
  }
  return x;
}

}  // namespace rsp::core
