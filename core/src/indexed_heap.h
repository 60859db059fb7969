// Private: a min-heap of items 0 .. n-1 with decrease-key, for the frontier
// of Dijkstra's and Prim's algorithms over the neighbour graph.
//
// A lazy std::priority_queue pushes an entry every time a sample's distance
// improves and skips the stale ones when they surface; here each sample is
// in the heap at most once and an improvement moves it up in place, so the
// heap holds at most one entry per sample (a few times fewer) and nothing is
// popped for nothing. Items come out in ascending (key, item) order, which is
// the order a lazy queue of (key, item) pairs pops its live entries in: the
// algorithms run exactly as they would with one. Four children per node:
// shallower than a binary heap, and a node's children share a cache line.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace ogskel {

template <typename Key>
class IndexedMinHeap {
 public:
  explicit IndexedMinHeap(std::size_t items) : slot_(items, kAbsent) {}

  bool empty() const { return heap_.empty(); }

  // Inserts `item` with `key`, or lowers its key to `key` when it is in the
  // heap already (`key` must not be above its current key).
  void Push(std::uint32_t item, Key key) {
    std::uint32_t at = slot_[item];
    if (at == kAbsent) {
      at = static_cast<std::uint32_t>(heap_.size());
      heap_.push_back({key, item});
    } else {
      heap_[at].key = key;
    }
    SiftUp(at);
  }

  // The least (key, item), removed.
  std::pair<Key, std::uint32_t> Pop() {
    const Entry top = heap_.front();
    slot_[top.item] = kAbsent;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) {
      heap_.front() = last;
      SiftDown(0);
    }
    return {top.key, top.item};
  }

 private:
  static constexpr std::uint32_t kAbsent = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::size_t kArity = 4;

  struct Entry {
    Key key;
    std::uint32_t item;
    bool operator<(const Entry& o) const { return key < o.key || (key == o.key && item < o.item); }
  };

  void SiftUp(std::uint32_t at) {
    const Entry e = heap_[at];
    while (at > 0) {
      const std::uint32_t parent = static_cast<std::uint32_t>((at - 1) / kArity);
      if (!(e < heap_[parent])) break;
      heap_[at] = heap_[parent];
      slot_[heap_[at].item] = at;
      at = parent;
    }
    heap_[at] = e;
    slot_[e.item] = at;
  }

  void SiftDown(std::uint32_t at) {
    const Entry e = heap_[at];
    const std::size_t n = heap_.size();
    for (;;) {
      const std::size_t first = kArity * std::size_t{at} + 1;
      if (first >= n) break;
      std::size_t least = first;
      const std::size_t end = std::min(first + kArity, n);
      for (std::size_t c = first + 1; c < end; ++c) {
        if (heap_[c] < heap_[least]) least = c;
      }
      if (!(heap_[least] < e)) break;
      heap_[at] = heap_[least];
      slot_[heap_[at].item] = at;
      at = static_cast<std::uint32_t>(least);
    }
    heap_[at] = e;
    slot_[e.item] = at;
  }

  std::vector<Entry> heap_;
  std::vector<std::uint32_t> slot_;  // item -> its index in heap_, or kAbsent
};

}  // namespace ogskel
