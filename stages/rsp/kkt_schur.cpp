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
  // Column by column with a marker array instead of triplets (0.69 -> ~0.1 s at 50k faces: the
  // 2.7M-entry triplet and pair lists mostly cost page faults); the pattern and the slot order
  // (h_*, p_* below) are exactly those of the triplet construction of session 8.
  const int* outer = k.outerIndexPtr();
  const int* inner = k.innerIndexPtr();
  const int size = static_cast<int>(k.cols());
  RSP_ASSERT(k.rows() == size && n_ <= size, "KktSchurSpd: bad KKT size " << k.rows() << "x" << k.cols());
  const int m = size - n_;
  // Primal rows of each dual column d (rows sorted: primal rows first): [outer[n + d], b_end[d]).
  std::vector<int> b_end(m);
  size_t num_p = 0;
  for (int d = 0; d < m; ++d) {
    int end = outer[n_ + d];
    while (end < outer[n_ + d + 1] && inner[end] < n_) ++end;
    b_end[d] = end;
    const size_t len = static_cast<size_t>(end - outer[n_ + d]);
    num_p += len * (len + 1) / 2;
  }
  // B^T by primal column (counting sort): the dual columns that touch primal column c, ascending.
  std::vector<int> bt_outer(n_ + 1, 0), bt_cols;
  for (int d = 0; d < m; ++d)
    for (int q = outer[n_ + d]; q < b_end[d]; ++q) ++bt_outer[inner[q] + 1];
  for (int c = 0; c < n_; ++c) bt_outer[c + 1] += bt_outer[c];
  bt_cols.resize(bt_outer[n_]);
  {
    std::vector<int> fill(bt_outer.begin(), bt_outer.end() - 1);
    for (int d = 0; d < m; ++d)
      for (int q = outer[n_ + d]; q < b_end[d]; ++q) bt_cols[fill[inner[q]]++] = d;
  }
  // Lower pattern of S = H + B^T B (+ the diagonal): column c holds the rows r >= c of H's column c
  // and of every dual column that touches c.
  std::vector<int> s_outer(n_ + 1, 0), s_inner, mark(n_, -1), rows;
  s_inner.reserve(static_cast<size_t>(outer[n_]) + num_p / 2 + n_);
  h_src_.clear();
  h_dst_.clear();
  std::vector<int> pos(n_, -1);
  for (int c = 0; c < n_; ++c) {
    rows.clear();
    auto add = [&](int r) {
      if (mark[r] != c) mark[r] = c, rows.push_back(r);
    };
    add(c);
    for (int q = outer[c]; q < outer[c + 1]; ++q)
      if (inner[q] >= c && inner[q] < n_) add(inner[q]);
    for (int t = bt_outer[c]; t < bt_outer[c + 1]; ++t) {
      const int d = bt_cols[t];
      for (int q = b_end[d] - 1; q >= outer[n_ + d] && inner[q] >= c; --q) add(inner[q]);
    }
    std::sort(rows.begin(), rows.end());
    for (int r : rows) pos[r] = static_cast<int>(s_inner.size()), s_inner.push_back(r);
    s_outer[c + 1] = static_cast<int>(s_inner.size());
    for (int q = outer[c]; q < outer[c + 1]; ++q)
      if (inner[q] >= c && inner[q] < n_) h_src_.push_back(q), h_dst_.push_back(pos[inner[q]]);
  }
  const int nnz = static_cast<int>(s_inner.size());
  s_.resize(n_, n_);
  s_.resizeNonZeros(nnz);
  std::copy(s_outer.begin(), s_outer.end(), s_.outerIndexPtr());
  std::copy(s_inner.begin(), s_inner.end(), s_.innerIndexPtr());
  std::fill(s_.valuePtr(), s_.valuePtr() + nnz, 0.0);
  auto index = [&](int r, int c) {
    const int* b = s_.innerIndexPtr() + s_.outerIndexPtr()[c];
    const int* e = s_.innerIndexPtr() + s_.outerIndexPtr()[c + 1];
    return static_cast<int>(std::lower_bound(b, e, r) - s_.innerIndexPtr());
  };
  p_a_.clear();
  p_b_.clear();
  p_dst_.clear();
  p_a_.reserve(num_p);
  p_b_.reserve(num_p);
  p_dst_.reserve(num_p);
  for (int d = 0; d < m; ++d)
    for (int qa = outer[n_ + d]; qa < b_end[d]; ++qa)
      for (int qb = outer[n_ + d]; qb <= qa; ++qb) {  // inner[qa] >= inner[qb]: lower triangle
        p_a_.push_back(qa);
        p_b_.push_back(qb);
        p_dst_.push_back(index(inner[qa], inner[qb]));
      }
  diag_.resize(n_);
  for (int c = 0; c < n_; ++c) diag_[c] = s_outer[c];  // rows r >= c sorted: the diagonal comes first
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
