#include "ogskel/core/octree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>

#include "absl/status/status.h"

namespace ogskel {
namespace {

// The low 11 bits of v spread so that there are two zero bits between each.
constexpr std::uint64_t Spread11(std::uint32_t v) {
  std::uint64_t out = 0;
  for (int b = 0; b < 11; ++b) out |= std::uint64_t((v >> b) & 1) << (3 * b);
  return out;
}

// Spread11 of every 11-bit value. Two lookups instead of the shift-and-mask
// cascade: encoding the 1M dragon's points took 17 ms of the octree's 49 ms,
// and takes 8 ms with the table.
constexpr auto kSpread11 = [] {
  std::array<std::uint64_t, 2048> t{};
  for (std::uint32_t v = 0; v < t.size(); ++v) t[v] = Spread11(v);
  return t;
}();

// Spreads the low 21 bits of v so that there are two zero bits between each.
inline std::uint64_t Spread3(std::uint32_t v) {
  return kSpread11[v & 0x7ff] | (kSpread11[(v >> 11) & 0x3ff] << 33);
}

inline std::uint64_t Encode(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return Spread3(x) | (Spread3(y) << 1) | (Spread3(z) << 2);
}

std::uint32_t Compact3(std::uint64_t v) {
  v &= 0x1249249249249249ULL;
  v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ULL;
  v = (v ^ (v >> 4)) & 0x100f00f00f00f00fULL;
  v = (v ^ (v >> 8)) & 0x1f0000ff0000ffULL;
  v = (v ^ (v >> 16)) & 0x1f00000000ffffULL;
  v = (v ^ (v >> 32)) & 0x1fffffULL;
  return static_cast<std::uint32_t>(v);
}

constexpr std::size_t kCancelStride = 1 << 16;  // points between cancellation checks
constexpr int kMortonBits = 3 * kMaxOctreeDepth;

// The radix sort orders codes by their top kRadixBits bits only: below them
// most cells of a scan hold one point or none (40 bits: 2^40 cells at depth
// 13.3), and ordering the few runs of equal top bits by the whole code (then
// the coordinates, see BuildOctree) gives the same order as sorting every
// bit, in 4 passes instead of 6.
constexpr int kRadixBits = 40;
constexpr int kRadixLow = kMortonBits - kRadixBits;

// Stable sort of (key, index) pairs by bits kRadixLow .. kMortonBits of key:
// one most-significant-digit pass on the top kBits bits, then each bucket
// (about n / 1024 pairs, in cache) by least-significant-digit passes on the
// rest, or by insertion when it is small. Four whole-array LSD passes
// scattered into 1024 buckets across all of memory each time; here only the
// first pass does, and the buckets' passes stay in cache. The same stable
// order. O(N).
bool RadixSort(std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& index,
               RunControl* control) {
  const std::size_t n = keys.size();
  constexpr int kBits = 10;
  constexpr int kPasses = kRadixBits / kBits;
  static_assert(kRadixBits % kBits == 0);
  constexpr std::size_t kBuckets = 1 << kBits;
  constexpr int kTopShift = kRadixLow + (kPasses - 1) * kBits;
  // Scratch, left uninitialised: every entry is written before it is read.
  const std::unique_ptr<std::uint64_t[]> keys_tmp(new std::uint64_t[n]);
  const std::unique_ptr<std::uint32_t[]> index_tmp(new std::uint32_t[n]);
  // The top digit, from keys into keys_tmp.
  std::vector<std::size_t> start(kBuckets + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[((keys[i] >> kTopShift) & (kBuckets - 1)) + 1];
  for (std::size_t b = 0; b < kBuckets; ++b) start[b + 1] += start[b];
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t to = fill[(keys[i] >> kTopShift) & (kBuckets - 1)]++;
      keys_tmp[to] = keys[i];
      index_tmp[to] = index[i];
    }
  }
  // Each bucket by the lower digits, from keys_tmp back into keys / index:
  // the passes alternate between the two, so their number must be odd.
  constexpr std::size_t kInsertion = 64;
  static_assert((kPasses - 1) % 2 == 1, "the bucket passes end in keys");
  std::vector<std::size_t> count((kPasses - 1) * kBuckets);
  for (std::size_t b = 0; b < kBuckets; ++b) {
    if ((b % 64) == 0 && control && control->cancelled()) return false;
    const std::size_t lo = start[b], hi = start[b + 1];
    if (hi - lo < kInsertion) {
      for (std::size_t i = lo; i < hi; ++i) {
        const std::uint64_t k = keys_tmp[i];
        const std::uint32_t x = index_tmp[i];
        std::size_t j = i;
        while (j > lo && (keys[j - 1] >> kRadixLow) > (k >> kRadixLow)) {
          keys[j] = keys[j - 1];
          index[j] = index[j - 1];
          --j;
        }
        keys[j] = k;
        index[j] = x;
      }
      continue;
    }
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t i = lo; i < hi; ++i) {
      for (int pass = 0; pass < kPasses - 1; ++pass) {
        ++count[pass * kBuckets + ((keys_tmp[i] >> (kRadixLow + pass * kBits)) & (kBuckets - 1))];
      }
    }
    std::uint64_t* from_k = keys_tmp.get();
    std::uint32_t* from_i = index_tmp.get();
    std::uint64_t* to_k = keys.data();
    std::uint32_t* to_i = index.data();
    for (int pass = 0; pass < kPasses - 1; ++pass) {
      std::size_t* c = count.data() + pass * kBuckets;
      std::size_t sum = lo;
      for (std::size_t d = 0; d < kBuckets; ++d) {
        const std::size_t k = c[d];
        c[d] = sum;
        sum += k;
      }
      const int shift = kRadixLow + pass * kBits;
      for (std::size_t i = lo; i < hi; ++i) {
        const std::size_t to = c[(from_k[i] >> shift) & (kBuckets - 1)]++;
        to_k[to] = from_k[i];
        to_i[to] = from_i[i];
      }
      std::swap(from_k, to_k);
      std::swap(from_i, to_i);
    }
  }
  return true;
}

}  // namespace

std::uint32_t EffectiveMaxPointsPerLeaf(const OctreeOptions& options, std::size_t n) {
  if (options.max_points_per_leaf != 0) return options.max_points_per_leaf;
  const auto k = static_cast<std::uint32_t>(std::ceil(std::sqrt(double(n))));
  return std::max<std::uint32_t>(1, k);
}

std::uint64_t MortonEncode(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return Encode(x, y, z);
}

std::int64_t Octree::FindLeaf(const std::array<std::int64_t, 3>& cell) const {
  constexpr std::int64_t kGrid = std::int64_t{1} << kMaxOctreeDepth;
  for (std::int64_t c : cell) {
    if (c < 0 || c >= kGrid) return -1;
  }
  const std::uint64_t code = MortonEncode(static_cast<std::uint32_t>(cell[0]),
                                          static_cast<std::uint32_t>(cell[1]),
                                          static_cast<std::uint32_t>(cell[2]));
  // The last leaf whose first code is <= code; it contains code iff code lies
  // within its span of 8^(levels below it) finest cells.
  auto it = std::upper_bound(leaves.begin(), leaves.end(), code,
                             [](std::uint64_t c, const OctreeLeaf& l) { return c < l.morton; });
  if (it == leaves.begin()) return -1;
  --it;
  const int levels_below = kMaxOctreeDepth - static_cast<int>(it->depth);
  const std::uint64_t cells = std::uint64_t{1} << (3 * levels_below);
  if (code - it->morton >= cells) return -1;
  return it - leaves.begin();
}

absl::StatusOr<Octree> BuildOctree(PointCloudView cloud, const OctreeOptions& options,
                                   RunControl* control, const std::vector<char>* exclude) {
  if (cloud.size > std::numeric_limits<std::uint32_t>::max() - 1) {
    return absl::InvalidArgumentError("the point cloud has more than 2^32 - 2 points");
  }
  auto excluded = [&](std::size_t i) { return exclude != nullptr && (*exclude)[i]; };
  std::size_t n = 0;  // points in the tree
  for (std::size_t i = 0; i < cloud.size; ++i) n += !excluded(i);
  if (n == 0) return absl::InvalidArgumentError("the point cloud is empty");
  Octree tree;
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  bool first_point = true;
  for (std::size_t i = 0; i < cloud.size; ++i) {
    if (excluded(i)) continue;
    const float* p = cloud.point(i);
    if (first_point) {
      for (int a = 0; a < 3; ++a) lo[a] = hi[a] = p[a];
      first_point = false;
    }
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(p[a]));
      hi[a] = std::max(hi[a], double(p[a]));
    }
  }
  double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  // A cube (paper: cells stay cubes so faces and the six labels are defined),
  // slightly enlarged so the max corner quantises inside the grid; all-equal
  // points get a unit cube.
  if (!(extent > 0)) extent = std::max(1.0, std::abs(lo[0]) * 1e-6);
  tree.cube_size = extent * (1 + 1e-6);
  for (int a = 0; a < 3; ++a) {
    tree.origin[a] = (lo[a] + hi[a]) / 2 - tree.cube_size / 2;
  }

  constexpr double kGrid = double(1u << kMaxOctreeDepth);
  const double scale = kGrid / tree.cube_size;
  std::vector<std::uint64_t> keys(n);
  tree.sorted_points.resize(n);
  for (std::size_t i = 0, k = 0; i < cloud.size; ++i) {
    if ((i % kCancelStride) == 0 && control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while building the octree");
    }
    if (excluded(i)) continue;
    const float* p = cloud.point(i);
    std::uint32_t q[3];
    // Clamped, then truncated: the same cell as the floor of the unclamped
    // value, without a call to floor.
    for (int a = 0; a < 3; ++a) {
      q[a] = static_cast<std::uint32_t>(std::clamp((double(p[a]) - tree.origin[a]) * scale, 0.0, kGrid - 1));
    }
    keys[k] = Encode(q[0], q[1], q[2]);
    tree.sorted_points[k] = static_cast<std::uint32_t>(i);
    ++k;
  }
  if (!RadixSort(keys, tree.sorted_points, control)) {
    return absl::CancelledError("skeletonize cancelled while sorting points");
  }
  // Runs of equal top bits (RadixSort): by the whole code, and points in one
  // finest cell by coordinates, not by input position, so that sums over a
  // leaf run in the same order for any input order.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> run;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && (keys[j] >> kRadixLow) == (keys[i] >> kRadixLow)) ++j;
    if (j - i > 1) {
      run.clear();
      for (std::size_t t = i; t < j; ++t) run.push_back({keys[t], tree.sorted_points[t]});
      std::sort(run.begin(), run.end(), [&](const auto& a, const auto& b) {
        if (a.first != b.first) return a.first < b.first;
        const float* pa = cloud.point(a.second);
        const float* pb = cloud.point(b.second);
        if (pa[0] != pb[0]) return pa[0] < pb[0];
        if (pa[1] != pb[1]) return pa[1] < pb[1];
        return pa[2] < pb[2];
      });
      for (std::size_t t = i; t < j; ++t) {
        keys[t] = run[t - i].first;
        tree.sorted_points[t] = run[t - i].second;
      }
    }
    i = j;
  }

  // Depth-first split in Morton order; children are contiguous key ranges,
  // located by binary search.
  struct Pending {
    std::uint64_t prefix;
    std::uint32_t depth, begin, end;
  };
  std::vector<Pending> stack;
  stack.push_back({0, 0, 0, static_cast<std::uint32_t>(n)});
  const std::uint32_t k = EffectiveMaxPointsPerLeaf(options, n);
  const std::uint32_t max_depth =
      static_cast<std::uint32_t>(std::clamp(options.max_depth, 1, kMaxOctreeDepth));
  std::size_t visited = 0;
  while (!stack.empty()) {
    const Pending cell = stack.back();
    stack.pop_back();
    if ((++visited % 4096) == 0 && control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while splitting the octree");
    }
    if (cell.end - cell.begin > k && cell.depth < max_depth) {
      const int shift = 3 * (kMaxOctreeDepth - int(cell.depth) - 1);
      std::uint32_t bounds[9];
      bounds[0] = cell.begin;
      bounds[8] = cell.end;
      for (std::uint64_t c = 1; c < 8; ++c) {
        const std::uint64_t first = cell.prefix | (c << shift);
        bounds[c] = static_cast<std::uint32_t>(
            std::lower_bound(keys.begin() + bounds[c - 1], keys.begin() + cell.end, first) -
            keys.begin());
      }
      for (int c = 7; c >= 0; --c) {
        if (bounds[c + 1] > bounds[c]) {
          stack.push_back({cell.prefix | (std::uint64_t(c) << shift), cell.depth + 1,
                           bounds[c], bounds[c + 1]});
        }
      }
      continue;
    }
    OctreeLeaf leaf;
    leaf.morton = cell.prefix;
    leaf.corner = {Compact3(cell.prefix), Compact3(cell.prefix >> 1), Compact3(cell.prefix >> 2)};
    leaf.depth = cell.depth;
    leaf.begin = cell.begin;
    leaf.end = cell.end;
    tree.deepest = std::max(tree.deepest, cell.depth);
    tree.leaves.push_back(leaf);
  }
  tree.sorted_codes = std::move(keys);
  return tree;
}

}  // namespace ogskel
