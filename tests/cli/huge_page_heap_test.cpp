#include "huge_page_heap.h"

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "gtest/gtest.h"

namespace ogskel::cli {
namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizerAllocator = true;
#else
constexpr bool kSanitizerAllocator = false;
#endif

// The kernel's transparent huge page mode, e.g. "always [madvise] never".
std::string ThpMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  return line;
}

// The THPeligible field of the /proc/self/smaps mapping that holds `at`
// (-1 when there is none).
int ThpEligible(std::uintptr_t at) {
  std::ifstream in("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= at && at < hi;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return std::stoi(line.substr(12));
  }
  return -1;
}

// ctest runs each test in a process of its own, so the heap is still small
// here, as it is at the start of `ogskel`'s main.
TEST(HugePageHeap, ReservesTheHeapAndLargeArraysComeFromIt) {
#if !defined(__linux__) || !defined(__GLIBC__)
  GTEST_SKIP() << "Linux with glibc only";
#endif
  unsetenv("OGSKEL_HUGE_PAGES");
  const HugePageHeap heap = ReserveHugePageHeap();
  if (kSanitizerAllocator) {
    // The sanitizer's allocator ignores mallopt and does not take memory
    // from the heap.
    EXPECT_NE(heap.skipped, nullptr);
    EXPECT_EQ(heap.bytes(), 0u);
    return;
  }
  ASSERT_EQ(heap.skipped, nullptr) << heap.skipped;
  EXPECT_EQ(heap.begin % (2u << 20), 0u);
  EXPECT_EQ(heap.end % (2u << 20), 0u);
  EXPECT_GE(heap.bytes(), kHugePageHeapBytes - (4u << 20));
  // A 1M-point cloud's array of positions (24 MiB) lands in the reserved
  // range, but for its start: the heap's old top chunk, below the first
  // 2 MiB boundary, is reused first.
  const std::size_t bytes = std::size_t{24} << 20;
  std::unique_ptr<char[]> array(new char[bytes]);
  const auto at = reinterpret_cast<std::uintptr_t>(array.get());
  EXPECT_LE(at + bytes, heap.end);
  EXPECT_GE(at + bytes, heap.begin + bytes - (4u << 20));
  if (ThpMode().find("[never]") == std::string::npos) {
    EXPECT_EQ(ThpEligible(heap.begin), 1) << ThpMode();
  }
}

TEST(HugePageHeap, OgskelHugePages0TurnsItOff) {
  setenv("OGSKEL_HUGE_PAGES", "0", 1);
  const HugePageHeap heap = ReserveHugePageHeap();
  unsetenv("OGSKEL_HUGE_PAGES");
  EXPECT_STREQ(heap.skipped, "OGSKEL_HUGE_PAGES=0");
  EXPECT_EQ(heap.bytes(), 0u);
}

}  // namespace
}  // namespace ogskel::cli
