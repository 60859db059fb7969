// huge_page_heap.h: the CLI process's heap, reserved once and backed by
// transparent huge pages, so that a large cloud's arrays do not fault in 4 KiB
// at a time.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ogskel::cli {

// What ReserveHugePageHeap did.
struct HugePageHeap {
  // The heap range marked for transparent huge pages: [begin, end), 2 MiB
  // aligned; empty when nothing was done.
  std::uintptr_t begin = 0, end = 0;
  // Why nothing was done, or null.
  const char* skipped = nullptr;

  std::size_t bytes() const { return end - begin; }
};

// The bytes of heap reserved up front: virtual address space only, committed
// as the run touches it. A cloud of a few million points fits (the 1M-point
// dragon peaks at 60 MiB); beyond it the heap grows as usual, on small pages.
inline constexpr std::size_t kHugePageHeapBytes = std::size_t{256} << 20;

// On Linux with glibc: grows the heap by kHugePageHeapBytes in one step, marks
// it MADV_HUGEPAGE, keeps glibc from returning it (M_TRIM_THRESHOLD) and from
// serving arrays of up to 32 MiB with mmap instead (M_MMAP_THRESHOLD). Call it
// first thing in main, before other threads exist; it affects the whole
// process. Does nothing elsewhere, under a sanitizer's allocator (the heap
// does not move), or when the environment sets OGSKEL_HUGE_PAGES=0.
//
// Why: a run allocates its arrays afresh and touches each page once, so on a
// virtual machine with costly page faults most of a large cloud's time went
// to faulting (the 1M-point dragon: 13,300 faults, 0.35 s; 1,000 and 0.23 s
// with this, bench/RESULTS.md). The skeleton is the same either way.
HugePageHeap ReserveHugePageHeap();

}  // namespace ogskel::cli
