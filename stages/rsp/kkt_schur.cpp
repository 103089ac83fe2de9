#include "stages/rsp/kkt_schur.h"

#include <algorithm>
#include <ctime>

#include "core/error.h"

namespace rsp::stages::rsp_detail {

using Eigen::VectorXd;

namespace {
double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
}  // namespace

KktSchurSpd::KktSchurSpd(int n, core::SparseOrdering ordering) : n_(n), solver_(core::SolverKind::spd) {
  solver_.set_ordering(ordering);
}

void KktSchurSpd::build_pattern(const core::SparseMatrix& k) {
  const int* outer = k.outerIndexPtr();
  const int* inner = k.innerIndexPtr();
  const int size = static_cast<int>(k.cols());
  RSP_ASSERT(k.rows() == size && n_ <= size, "KktSchurSpd: bad KKT size " << k.rows() << "x" << k.cols());
  std::vector<Eigen::Triplet<double, int>> trips;
  std::vector<std::pair<int, int>> h_rc, p_rc;
  for (int c = 0; c < n_; ++c)
    for (int q = outer[c]; q < outer[c + 1]; ++q)
      if (inner[q] >= c && inner[q] < n_) {
        h_src_.push_back(q);
        h_rc.emplace_back(inner[q], c);
      }
  for (int d = n_; d < size; ++d) {
    int end = outer[d];
    while (end < outer[d + 1] && inner[end] < n_) ++end;  // rows sorted: primal rows first
    for (int qa = outer[d]; qa < end; ++qa)
      for (int qb = outer[d]; qb <= qa; ++qb) {  // inner[qa] >= inner[qb]: lower triangle
        p_a_.push_back(qa);
        p_b_.push_back(qb);
        p_rc.emplace_back(inner[qa], inner[qb]);
      }
  }
  trips.reserve(h_rc.size() + p_rc.size() + n_);
  for (const auto& [r, c] : h_rc) trips.emplace_back(r, c, 1.0);
  for (const auto& [r, c] : p_rc) trips.emplace_back(r, c, 1.0);
  for (int c = 0; c < n_; ++c) trips.emplace_back(c, c, 1.0);  // explicit diagonal
  s_.resize(n_, n_);
  s_.setFromTriplets(trips.begin(), trips.end());
  s_.makeCompressed();
  auto index = [&](int r, int c) {
    const int* b = s_.innerIndexPtr() + s_.outerIndexPtr()[c];
    const int* e = s_.innerIndexPtr() + s_.outerIndexPtr()[c + 1];
    return static_cast<int>(std::lower_bound(b, e, r) - s_.innerIndexPtr());
  };
  h_dst_.resize(h_rc.size());
  for (size_t i = 0; i < h_rc.size(); ++i) h_dst_[i] = index(h_rc[i].first, h_rc[i].second);
  p_dst_.resize(p_rc.size());
  for (size_t i = 0; i < p_rc.size(); ++i) p_dst_[i] = index(p_rc[i].first, p_rc[i].second);
  diag_.resize(n_);
  for (int c = 0; c < n_; ++c) diag_[c] = index(c, c);
}

void KktSchurSpd::factorize(const core::SparseMatrix& k, double dc, double diag_shift) {
  times_ = PhaseTimes{};
  double t = cpu_now();
  auto lap = [&](double& into) {
    const double now = cpu_now();
    into += now - t;
    t = now;
  };
  if (!analyzed_) build_pattern(k), lap(times_.pattern);
  const double* kv = k.valuePtr();
  double* sv = s_.valuePtr();
  std::fill(sv, sv + s_.nonZeros(), 0.0);
  for (size_t i = 0; i < h_src_.size(); ++i) sv[h_dst_[i]] += kv[h_src_[i]];
  const double inv = 1.0 / dc;
  for (size_t i = 0; i < p_dst_.size(); ++i) sv[p_dst_[i]] += kv[p_a_[i]] * kv[p_b_[i]] * inv;
  if (diag_shift > 0)
    for (int d : diag_) sv[d] *= 1.0 + diag_shift;
  lap(times_.refill);
  if (!analyzed_) {
    solver_.analyze(s_);
    analyzed_ = true;
    lap(times_.analyze);
  }
  try {
    solver_.factorize(s_);  // throws when S is not positive definite
  } catch (...) {
    lap(times_.numeric);
    throw;
  }
  lap(times_.numeric);
  dc_ = dc;
  // Keep B (the primal rows of the dual columns) of this k: apply() inverts this k_reg even after
  // the caller refills k.
  const int size = static_cast<int>(k.cols());
  const int* outer = k.outerIndexPtr();
  const int* inner = k.innerIndexPtr();
  b_outer_.assign(1, 0);
  b_rows_.clear();
  b_vals_.clear();
  for (int d = n_; d < size; ++d) {
    for (int q = outer[d]; q < outer[d + 1] && inner[q] < n_; ++q) {
      b_rows_.push_back(inner[q]);
      b_vals_.push_back(kv[q]);
    }
    b_outer_.push_back(static_cast<int>(b_rows_.size()));
  }
}

VectorXd KktSchurSpd::apply(const VectorXd& r) const {
  const int m = static_cast<int>(b_outer_.size()) - 1;
  const double inv = 1.0 / dc_;
  VectorXd t = r.head(n_);
  for (int j = 0; j < m; ++j) {
    const double ry = r[n_ + j] * inv;
    if (ry == 0.0) continue;
    for (int q = b_outer_[j]; q < b_outer_[j + 1]; ++q) t[b_rows_[q]] += b_vals_[q] * ry;
  }
  VectorXd y(n_ + m);
  y.head(n_) = solver_.solve(t);
  for (int j = 0; j < m; ++j) {
    double s = -r[n_ + j];
    for (int q = b_outer_[j]; q < b_outer_[j + 1]; ++q) s += b_vals_[q] * y[b_rows_[q]];
    y[n_ + j] = s * inv;
  }
  return y;
}

}  // namespace rsp::stages::rsp_detail
