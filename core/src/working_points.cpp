#include "ogskel/core/working_points.h"

#include <algorithm>
#include <array>
#include <bit>

#include "absl/status/status.h"

namespace ogskel {
namespace {

// A sample never stands for points of two cells of the depth with at most
// cap / kSamplesPerBoundCell cells (a few sample spacings across): the run of
// points it stands for can span a jump of the Morton curve, between parts of
// the cloud far apart.
constexpr std::uint64_t kSamplesPerBoundCell = 4;

// Points between two cancellation checks.
constexpr std::size_t kCancelStride = 65536;

absl::Status Cancelled() { return absl::CancelledError("skeletonize cancelled while sampling the cloud"); }

}  // namespace

absl::StatusOr<WorkingPoints> SampleCloud(const Octree& tree, PointCloudView cloud,
                                          const SamplingOptions& options, RunControl* control) {
  const std::vector<std::uint64_t>& codes = tree.sorted_codes;
  const std::size_t n = codes.size();
  const std::uint64_t cap = options.max_working_points;
  // cells[d]: non-empty cells at depth d. Two neighbours in Morton order lie in
  // different cells at every depth at or below the one where their codes first
  // differ, so one pass gives the count at every depth. At the finest depth
  // they are the distinct points (up to the octree's resolution).
  std::array<std::uint64_t, kMaxOctreeDepth + 1> cells{};
  for (std::size_t i = 1; i < n; ++i) {
    const std::uint64_t x = codes[i] ^ codes[i - 1];
    if (x == 0) continue;
    const int bit = 63 - std::countl_zero(x);
    ++cells[kMaxOctreeDepth - bit / 3];
  }
  cells[0] = n > 0 ? 1 : 0;
  for (int d = 1; d <= kMaxOctreeDepth; ++d) cells[d] += cells[d - 1];
  const std::uint64_t distinct = cells[kMaxOctreeDepth];
  const std::uint64_t samples = std::min(distinct, cap);

  // Sample r is the run of distinct points [r D / S, (r + 1) D / S) in Morton
  // order (D distinct points, S samples). middle[r]: the first point (in
  // sorted order) of the run's middle distinct point; run_start[r]: of its
  // first.
  std::vector<std::size_t> middle, run_start;
  middle.reserve(samples);
  run_start.reserve(samples);
  std::uint64_t next_run = 0, mid = 0;
  for (std::size_t i = 0, d = 0; i < n; ++i) {
    if ((i % kCancelStride) == 0 && control && control->cancelled()) return Cancelled();
    if (i > 0 && codes[i] == codes[i - 1]) continue;
    if (d == next_run) {
      const std::uint64_t run_end = (run_start.size() + 1) * distinct / samples;
      run_start.push_back(i);
      mid = d + (run_end - d - 1) / 2;
      next_run = run_end;
    }
    if (d == mid) middle.push_back(i);
    ++d;
  }

  // A sample's position averages the points of its run around its middle
  // one: those in the middle one's cell of `depth`, one level finer than the
  // deepest with at most S cells (so about half a sample spacing across).
  // Under the cap every distinct point is a sample of its own, at the
  // centroid of its duplicates.
  WorkingPoints out;
  out.depth = kMaxOctreeDepth;
  if (distinct > cap) {
    int coarse = 0;
    while (coarse < kMaxOctreeDepth && cells[coarse + 1] <= samples) ++coarse;
    out.depth = std::min(coarse + 1, kMaxOctreeDepth);
  }
  int bound_depth = 0;
  while (bound_depth < kMaxOctreeDepth && cells[bound_depth + 1] <= cap / kSamplesPerBoundCell) ++bound_depth;
  const int shift = 3 * (kMaxOctreeDepth - out.depth);
  const int bound_shift = 3 * (kMaxOctreeDepth - bound_depth);
  out.position.reserve(samples);
  out.weight.reserve(samples);
  out.first.reserve(samples + 1);
  out.first.push_back(0);
  for (std::size_t s = 0; s < samples; ++s) {
    if ((s % 4096) == 0 && control && control->cancelled()) return Cancelled();
    // The points sample s stands for: its run, except that where the Morton
    // curve jumps from one cell of bound_depth to another between two
    // samples' middle points, the points after the jump go to the next one.
    std::size_t end = n;
    if (s + 1 < samples) {
      end = run_start[s + 1];
      for (std::size_t i = middle[s] + 1; i <= middle[s + 1]; ++i) {
        if ((codes[i] >> bound_shift) != (codes[i - 1] >> bound_shift)) {
          end = i;
          break;
        }
      }
    }
    const std::size_t begin = out.first.back();
    const std::uint64_t cell = codes[middle[s]] >> shift;
    double sum[3] = {0, 0, 0};
    double count = 0;
    for (std::size_t k = begin; k < end; ++k) {
      if ((codes[k] >> shift) != cell) continue;
      const float* p = cloud.point(tree.sorted_points[k]);
      for (int a = 0; a < 3; ++a) sum[a] += p[a];
      ++count;
    }
    out.position.push_back({sum[0] / count, sum[1] / count, sum[2] / count});
    out.weight.push_back(double(end - begin));
    out.first.push_back(static_cast<std::uint32_t>(end));
  }
  return out;
}

}  // namespace ogskel
