// IndexedMinHeap (a private helper of the core, core/src/indexed_heap.h): a
// Dijkstra-like run of pushes, decreases and pops gives exactly the items, in
// exactly the order, that a lazy std::priority_queue of (key, item) gives.
#include "indexed_heap.h"

#include <cstdint>
#include <functional>
#include <queue>
#include <random>
#include <utility>
#include <vector>

#include "gtest/gtest.h"

namespace ogskel {
namespace {

TEST(IndexedMinHeap, PopsInTheOrderOfALazyPriorityQueue) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 50; ++trial) {
    const std::uint32_t n = 1 + rng() % 300;
    // Few distinct keys, so that ties (broken by item) are common.
    std::uniform_int_distribution<int> key_of(0, trial % 2 == 0 ? 5 : 1000);
    IndexedMinHeap<int> heap(n);
    std::priority_queue<std::pair<int, std::uint32_t>, std::vector<std::pair<int, std::uint32_t>>, std::greater<>>
        lazy;
    std::vector<int> best(n, 1 << 30);
    std::vector<char> done(n, 0);
    auto offer = [&](std::uint32_t item, int key) {
      if (done[item] || key >= best[item]) return;
      best[item] = key;
      heap.Push(item, key);
      lazy.push({key, item});
    };
    offer(rng() % n, key_of(rng));
    std::size_t popped = 0;
    while (!heap.empty()) {
      const auto got = heap.Pop();
      while (done[lazy.top().second] || lazy.top().first > best[lazy.top().second]) lazy.pop();
      ASSERT_EQ(got, lazy.top()) << "trial " << trial << " pop " << popped;
      lazy.pop();
      done[got.second] = 1;
      ++popped;
      // Reach a few random items, some already in the heap (a decrease).
      for (int t = 0; t < 3; ++t) offer(rng() % n, got.first + key_of(rng) - 2);
    }
    while (!lazy.empty() && (done[lazy.top().second] || lazy.top().first > best[lazy.top().second])) lazy.pop();
    EXPECT_TRUE(lazy.empty()) << "trial " << trial;
    EXPECT_GT(popped, 0u);
  }
}

}  // namespace
}  // namespace ogskel
