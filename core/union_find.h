// Disjoint sets over 0..n-1 with path halving; the smaller index becomes the root, so roots (and
// anything labelled by them) do not depend on the order of unite() calls.
#pragma once
#include <algorithm>
#include <numeric>
#include <vector>

namespace rsp::core {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // Returns false when a and b were already in one set.
  bool unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent[std::max(a, b)] = std::min(a, b);
    return true;
  }
};

}  // namespace rsp::core
