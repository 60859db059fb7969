// Private: disjoint sets over 0 .. n-1 (path halving). The smaller id becomes
// the root of a union, so roots and everything derived from them do not depend
// on the order of the unions.
#pragma once

#include <cstdint>
#include <numeric>
#include <vector>

namespace ogskel {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }

  std::uint32_t Find(std::uint32_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  // Joins the sets of a and b; false when they were already one set.
  bool Union(std::uint32_t a, std::uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    if (a > b) std::swap(a, b);
    parent_[b] = a;
    return true;
  }
  std::size_t size() const { return parent_.size(); }

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace ogskel
