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

  // Builds the compressed pattern and the slot -> value index map.
  void finalize() {
    std::vector<Eigen::Triplet<double, int>> trips;
    trips.reserve(entries_.size());
    for (const auto& [r, c] : entries_) trips.emplace_back(r, c, 1.0);
    matrix_.resize(rows_, cols_);
    matrix_.setFromTriplets(trips.begin(), trips.end());
    matrix_.makeCompressed();
    slot_index_.resize(entries_.size());
    const int* outer = matrix_.outerIndexPtr();
    const int* inner = matrix_.innerIndexPtr();
    for (size_t s = 0; s < entries_.size(); ++s) {
      const auto [r, c] = entries_[s];
      const int* begin = inner + outer[c];
      const int* end = inner + outer[c + 1];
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
