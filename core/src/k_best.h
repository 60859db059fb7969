// Private: the k nearest points found so far by a search (the k-d tree's and
// the point grid's k-nearest queries), sorted by (squared distance, index).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace ogskel {

class KBest {
 public:
  using Neighbor = std::pair<double, std::uint32_t>;  // (squared distance, index)

  // Fills `out` (cleared here), which must outlive the search.
  KBest(std::size_t k, std::vector<Neighbor>* out) : k_(k), best_(*out) {
    best_.clear();
    best_.reserve(k);
  }

  // The k-th squared distance so far (infinity until k are found): nothing
  // farther can enter. A reference, so that a search can prune with it.
  const double& worst() const { return worst_; }
  std::size_t size() const { return best_.size(); }
  bool full() const { return best_.size() == k_; }

  // A candidate enters at the end and moves down to its place; ties go to
  // the lower index, so the result does not depend on the order of offers.
  void Offer(double d2, std::uint32_t id) {
    if (d2 > worst_) return;
    const Neighbor cand{d2, id};
    if (best_.size() < k_) {
      best_.push_back(cand);
    } else if (cand < best_.back()) {
      best_.back() = cand;
    } else {
      return;
    }
    for (std::size_t j = best_.size() - 1; j > 0 && cand < best_[j - 1]; --j) std::swap(best_[j], best_[j - 1]);
    if (best_.size() == k_) worst_ = best_.back().first;
  }

 private:
  std::size_t k_;
  std::vector<Neighbor>& best_;
  double worst_ = std::numeric_limits<double>::infinity();
};

}  // namespace ogskel
