// A sparse matrix whose pattern is fixed once and whose values are refilled many times
// (Newton iterations, RSP_MATH 10): every contribution registered with add() gets a slot; after
// finalize(), refill values by zeroing and accumulating per slot, without re-sorting triplets.
#pragma once
#include <Eigen/SparseCore>
#include <algorithm>
#include <utility>
#include <vector>

namespace rsp::stages::rsp_detail {

class SlotMatrix {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  SlotMatrix(int rows, int cols) : rows_(rows), cols_(cols) {}

  // Registers a contribution at (r, c); returns its slot id. Duplicates are summed.
  int add(int r, int c) {
    entries_.emplace_back(r, c);
    return static_cast<int>(entries_.size()) - 1;
  }
  int num_slots() const { return static_cast<int>(entries_.size()); }

  // Builds the compressed pattern and the slot -> value index map: a counting sort by column, then
  // the rows of each column sorted and deduplicated (the pattern setFromTriplets builds, without its
  // triplet copy and row-major temporary: 0.84 -> ~0.3 s at 50k faces, mostly page faults).
  void finalize() {
    std::vector<int> outer(cols_ + 1, 0);
    for (const auto& e : entries_) ++outer[e.second + 1];
    for (int c = 0; c < cols_; ++c) outer[c + 1] += outer[c];
    std::vector<int> rows(entries_.size());
    {
      std::vector<int> fill(outer.begin(), outer.end() - 1);
      for (const auto& [r, c] : entries_) rows[fill[c]++] = r;
    }
    int nnz = 0;
    for (int c = 0; c < cols_; ++c) {  // sort and deduplicate each column, compacting in place
      const int b = outer[c], e = outer[c + 1];
      std::sort(rows.begin() + b, rows.begin() + e);
      const int start = nnz;
      for (int q = b; q < e; ++q)
        if (q == b || rows[q] != rows[q - 1]) rows[nnz++] = rows[q];
      outer[c] = start;
    }
    outer[cols_] = nnz;
    matrix_.resize(rows_, cols_);
    matrix_.resizeNonZeros(nnz);
    std::copy(outer.begin(), outer.end(), matrix_.outerIndexPtr());
    std::copy(rows.begin(), rows.begin() + nnz, matrix_.innerIndexPtr());
    std::fill(matrix_.valuePtr(), matrix_.valuePtr() + nnz, 0.0);
    slot_index_.resize(entries_.size());
    const int* mo = matrix_.outerIndexPtr();
    const int* inner = matrix_.innerIndexPtr();
    for (size_t s = 0; s < entries_.size(); ++s) {
      const auto [r, c] = entries_[s];
      const int* begin = inner + mo[c];
      const int* end = inner + mo[c + 1];
      slot_index_[s] = static_cast<int>(std::lower_bound(begin, end, r) - inner);
    }
    entries_.clear();
    entries_.shrink_to_fit();
  }

  void set_zero() { std::fill(matrix_.valuePtr(), matrix_.valuePtr() + matrix_.nonZeros(), 0.0); }
  void accumulate(int slot, double value) { matrix_.valuePtr()[slot_index_[slot]] += value; }
  const Matrix& matrix() const { return matrix_; }

 private:
  int rows_, cols_;
  std::vector<std::pair<int, int>> entries_;
  std::vector<int> slot_index_;
  Matrix matrix_;
};

}  // namespace rsp::stages::rsp_detail
