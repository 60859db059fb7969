#include "ogskel/core/outlier_filter.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"

namespace ogskel {

double MedianLeafWidth(const Octree& tree) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> by_depth;  // (depth, points)
  by_depth.reserve(tree.leaves.size());
  double total = 0;
  for (const OctreeLeaf& leaf : tree.leaves) {
    by_depth.push_back({leaf.depth, leaf.size()});
    total += leaf.size();
  }
  // Larger cells first = ascending width.
  std::sort(by_depth.begin(), by_depth.end(), std::greater<>());
  double acc = 0;
  for (const auto& [depth, count] : by_depth) {
    acc += count;
    if (acc >= total / 2) return tree.cube_size / double(1u << depth);
  }
  return tree.cube_size;
}

absl::StatusOr<std::vector<char>> FindStrayPoints(const Octree& tree, PointCloudView cloud,
                                                  std::uint32_t min_neighbors,
                                                  RunControl* control) {
  std::vector<char> stray(cloud.size, 0);
  if (tree.leaves.empty()) return stray;
  const double median = MedianLeafWidth(tree);
  const int median_depth =
      static_cast<int>(std::lround(std::log2(tree.cube_size / median)));
  const int level = std::clamp(median_depth + 1, 1, kMaxOctreeDepth);
  const int shift = 3 * (kMaxOctreeDepth - level);

  // Voxel codes in sorted point order (non-decreasing: a prefix of the Morton
  // order), then runs.
  std::vector<std::uint64_t> voxel;     // unique codes
  std::vector<std::uint32_t> count;     // points per voxel
  std::vector<std::uint32_t> first;     // first sorted position of each voxel
  std::uint64_t last = ~std::uint64_t{0};
  for (std::size_t k = 0; k < tree.sorted_points.size(); ++k) {
    if ((k % 65536) == 0 && control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while filtering stray points");
    }
    const std::uint64_t code = tree.sorted_codes[k] >> shift;
    if (code != last) {
      voxel.push_back(code);
      count.push_back(0);
      first.push_back(static_cast<std::uint32_t>(k));
      last = code;
    }
    ++count.back();
  }
  first.push_back(static_cast<std::uint32_t>(tree.sorted_points.size()));

  const std::int64_t cells = std::int64_t{1} << level;
  auto decode = [](std::uint64_t code, int axis) {
    std::uint32_t v = 0;
    for (int bit = 0; bit < 21; ++bit) v |= std::uint32_t((code >> (3 * bit + axis)) & 1) << bit;
    return v;
  };
  for (std::size_t i = 0; i < voxel.size(); ++i) {
    if (count[i] >= min_neighbors) continue;  // dense enough by itself
    if ((i % 4096) == 0 && control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while filtering stray points");
    }
    const std::int64_t x = decode(voxel[i], 0), y = decode(voxel[i], 1), z = decode(voxel[i], 2);
    std::uint64_t around = 0;
    for (int dx = -1; dx <= 1 && around < min_neighbors; ++dx) {
      for (int dy = -1; dy <= 1 && around < min_neighbors; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int64_t nx = x + dx, ny = y + dy, nz = z + dz;
          if (nx < 0 || ny < 0 || nz < 0 || nx >= cells || ny >= cells || nz >= cells) continue;
          const std::uint64_t code = MortonEncode(std::uint32_t(nx), std::uint32_t(ny), std::uint32_t(nz));
          auto it = std::lower_bound(voxel.begin(), voxel.end(), code);
          if (it != voxel.end() && *it == code) around += count[it - voxel.begin()];
        }
      }
    }
    if (around >= min_neighbors) continue;
    for (std::uint32_t k = first[i]; k < first[i + 1]; ++k) stray[tree.sorted_points[k]] = 1;
  }
  return stray;
}

}  // namespace ogskel
