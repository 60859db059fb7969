#include "ogskel/core/octree.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "absl/status/status.h"

namespace ogskel {
namespace {

// Spreads the low 21 bits of v so that there are two zero bits between each.
std::uint64_t Spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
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

// LSD radix sort of (key, index) pairs on bits kRadixLow .. kMortonBits of
// key, 10 bits per pass, every pass's histogram counted in one read. Stable,
// O(N).
bool RadixSort(std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& index,
               RunControl* control) {
  const std::size_t n = keys.size();
  std::vector<std::uint64_t> keys_tmp(n);
  std::vector<std::uint32_t> index_tmp(n);
  constexpr int kBits = 10;
  constexpr int kPasses = kRadixBits / kBits;
  static_assert(kRadixBits % kBits == 0);
  constexpr std::size_t kBuckets = 1 << kBits;
  std::vector<std::size_t> count(kPasses * kBuckets, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int pass = 0; pass < kPasses; ++pass) {
      ++count[pass * kBuckets + ((keys[i] >> (kRadixLow + pass * kBits)) & (kBuckets - 1))];
    }
  }
  for (int pass = 0; pass < kPasses; ++pass) {
    if (control && control->cancelled()) return false;
    std::size_t* c = count.data() + pass * kBuckets;
    std::size_t sum = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      const std::size_t k = c[b];
      c[b] = sum;
      sum += k;
    }
    const int shift = kRadixLow + pass * kBits;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t to = c[(keys[i] >> shift) & (kBuckets - 1)]++;
      keys_tmp[to] = keys[i];
      index_tmp[to] = index[i];
    }
    keys.swap(keys_tmp);
    index.swap(index_tmp);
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
  return Spread3(x) | (Spread3(y) << 1) | (Spread3(z) << 2);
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
    for (int a = 0; a < 3; ++a) {
      const double g = std::floor((double(p[a]) - tree.origin[a]) * scale);
      q[a] = static_cast<std::uint32_t>(std::clamp(g, 0.0, kGrid - 1));
    }
    keys[k] = MortonEncode(q[0], q[1], q[2]);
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
