#include "ogskel/core/working_points.h"

#include <algorithm>
#include <bit>

#include "absl/status/status.h"

namespace ogskel {
namespace {

// How many points ahead SampleCloud asks for a point's coordinates (on the
// 1M dragon its share of the run fell from 6.2 to 4.7 %; 48 ahead did no
// better).
constexpr std::size_t kPrefetchAhead = 16;

}  // namespace

absl::StatusOr<WorkingPoints> SampleCloud(const Octree& tree, PointCloudView cloud,
                                          const SamplingOptions& options, RunControl* control) {
  const std::vector<std::uint64_t>& codes = tree.sorted_codes;
  const std::size_t n = codes.size();
  // cells[d]: non-empty cells at depth d. Two neighbours in Morton order lie in
  // different cells at every depth at or below the one where their codes first
  // differ, so one pass gives the count at every depth.
  std::array<std::uint64_t, kMaxOctreeDepth + 2> first_split{};
  for (std::size_t i = 1; i < n; ++i) {
    const std::uint64_t x = codes[i] ^ codes[i - 1];
    if (x == 0) continue;
    const int bit = 63 - std::countl_zero(x);
    ++first_split[kMaxOctreeDepth - bit / 3];
  }
  WorkingPoints out;
  out.depth = 0;
  std::uint64_t cells = 1;
  for (int d = 1; d <= kMaxOctreeDepth; ++d) {
    cells += first_split[d];
    if (cells > options.max_working_points) break;
    out.depth = d;
  }
  const int shift = 3 * (kMaxOctreeDepth - out.depth);
  out.first.push_back(0);
  for (std::size_t i = 0; i < n;) {
    if (control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while sampling the cloud");
    }
    std::size_t j = i + 1;
    const std::uint64_t cell = codes[i] >> shift;
    while (j < n && (codes[j] >> shift) == cell) ++j;
    double s[3] = {0, 0, 0};
    for (std::size_t k = i; k < j; ++k) {
      // The points are read in Morton order, scattered over the cloud: the
      // read of one some way ahead is started now.
      if (k + kPrefetchAhead < n) __builtin_prefetch(cloud.point(tree.sorted_points[k + kPrefetchAhead]));
      const float* p = cloud.point(tree.sorted_points[k]);
      for (int a = 0; a < 3; ++a) s[a] += p[a];
    }
    const double w = double(j - i);
    out.position.push_back({s[0] / w, s[1] / w, s[2] / w});
    out.weight.push_back(w);
    out.first.push_back(static_cast<std::uint32_t>(j));
    i = j;
  }
  return out;
}

}  // namespace ogskel
