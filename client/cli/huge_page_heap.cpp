#include "huge_page_heap.h"

#include <cstdlib>
#include <cstring>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace ogskel::cli {

HugePageHeap ReserveHugePageHeap() {
  HugePageHeap out;
  if (const char* env = std::getenv("OGSKEL_HUGE_PAGES"); env != nullptr && std::strcmp(env, "0") == 0) {
    out.skipped = "OGSKEL_HUGE_PAGES=0";
    return out;
  }
#if defined(__linux__) && defined(__GLIBC__)
  constexpr std::size_t kHugePage = std::size_t{2} << 20;
  // glibc's largest mmap threshold on 64-bit systems (DEFAULT_MMAP_THRESHOLD_MAX):
  // arrays up to this size are then carved from the reserved heap.
  constexpr int kMmapThreshold = 32 << 20;
  // A request above the top chunk's free space, so that malloc extends the
  // heap by it plus M_TOP_PAD.
  constexpr std::size_t kProbe = std::size_t{1} << 20;
  if (mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 0 || mallopt(M_TRIM_THRESHOLD, 1 << 30) == 0 ||
      mallopt(M_TOP_PAD, static_cast<int>(kHugePageHeapBytes)) == 0) {
    out.skipped = "mallopt refused";
    return out;
  }
  const auto before = reinterpret_cast<std::uintptr_t>(sbrk(0));
  void* probe = std::malloc(kProbe);
  const auto after = reinterpret_cast<std::uintptr_t>(sbrk(0));
  mallopt(M_TOP_PAD, 128 << 10);  // glibc's default again, for later growth
  const auto at = reinterpret_cast<std::uintptr_t>(probe);
  // Only when the probe came from the heap just grown (it starts in the old
  // top chunk and runs into the new space): a sanitizer's allocator, or a
  // heap that could not grow (strict overcommit, a full address space),
  // leaves the break where it was.
  if (probe == nullptr || after < before + kHugePageHeapBytes || at >= after || at + kProbe <= before) {
    std::free(probe);
    out.skipped = "the heap did not grow";
    return out;
  }
  out.begin = (before + kHugePage - 1) & ~(kHugePage - 1);
  out.end = after & ~(kHugePage - 1);
  if (madvise(reinterpret_cast<void*>(out.begin), out.end - out.begin, MADV_HUGEPAGE) != 0) {
    out = {};
    out.skipped = "madvise(MADV_HUGEPAGE) failed";
  }
  std::free(probe);
#else
  out.skipped = "not Linux with glibc";
#endif
  return out;
}

}  // namespace ogskel::cli
