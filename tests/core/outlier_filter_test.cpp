// Stray-point filter (FindStrayPoints, MedianLeafWidth).
#include "ogskel/core/outlier_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/core/octree.h"
#include "ogskel/synthetic/shapes.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

using testing_util::Cloud;
using testing_util::View;

Octree Build(const Cloud& cloud, std::uint32_t k) {
  auto tree = BuildOctree(View(cloud), OctreeOptions{k, 20}, nullptr);
  EXPECT_TRUE(tree.ok()) << tree.status();
  return tree.ok() ? *std::move(tree) : Octree{};
}

TEST(MedianLeafWidth, IsThePointWeightedMedianOfLeafWidths) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Cloud cloud = testing_util::ClusteredCloud(5000, seed);
    const Octree tree = Build(cloud, 16);
    std::vector<std::pair<double, double>> widths;  // (width, points)
    for (const OctreeLeaf& leaf : tree.leaves) widths.push_back({tree.cell_width(leaf), leaf.size()});
    std::sort(widths.begin(), widths.end());
    double acc = 0, want = 0;
    for (const auto& [w, c] : widths) {
      acc += c;
      if (acc >= 5000.0 / 2) {
        want = w;
        break;
      }
    }
    EXPECT_DOUBLE_EQ(MedianLeafWidth(tree), want);
    // Not trivially the extremes: the clustered cloud has several sizes.
    EXPECT_LT(widths.front().first, widths.back().first);
  }
  // One leaf: the root cube.
  const Cloud few = testing_util::UniformCloud(5, 4);
  const Octree root = Build(few, 10);
  EXPECT_DOUBLE_EQ(MedianLeafWidth(root), root.cube_size);
}

struct TubeWithOutliers {
  Cloud cloud;
  std::size_t surface = 0;  // points [0, surface) are the tube, the rest outliers
};

// A synthetic tube scan plus isolated points, each at least 3 radii from
// every surface point and from each other.
TubeWithOutliers MakeTubeWithOutliers(int outliers, std::uint64_t seed) {
  synthetic::ScanOptions so;
  so.points = 20000;
  so.seed = seed;
  const synthetic::Scan scan = synthetic::GenerateScan(synthetic::Shape::kTube, so);
  TubeWithOutliers t;
  t.cloud = scan.xyz;
  t.surface = scan.xyz.size() / 3;
  std::array<double, 3> lo, hi;
  for (int a = 0; a < 3; ++a) lo[a] = hi[a] = t.cloud[a];
  for (std::size_t i = 0; i < t.surface; ++i) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(t.cloud[3 * i + a]));
      hi[a] = std::max(hi[a], double(t.cloud[3 * i + a]));
    }
  }
  std::mt19937_64 rng(seed * 7 + 1);
  std::vector<std::uniform_real_distribution<double>> coord;
  for (int a = 0; a < 3; ++a) coord.emplace_back(lo[a] - 3, hi[a] + 3);
  const double min_d2 = 3.0 * 3.0 * so.radius * so.radius;
  int added = 0;
  for (int attempt = 0; attempt < 100000 && added < outliers; ++attempt) {
    const double p[3] = {coord[0](rng), coord[1](rng), coord[2](rng)};
    bool ok = true;
    for (std::size_t i = 0; i < t.cloud.size() / 3 && ok; ++i) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) d2 += (p[a] - t.cloud[3 * i + a]) * (p[a] - t.cloud[3 * i + a]);
      ok = d2 >= min_d2;
    }
    if (!ok) continue;
    for (double v : p) t.cloud.push_back(float(v));
    ++added;
  }
  EXPECT_EQ(added, outliers);
  return t;
}

TEST(FindStrayPoints, FlagsIsolatedPointsNotTheSurface) {
  for (std::uint64_t seed : {1, 2}) {
    SCOPED_TRACE(seed);
    const TubeWithOutliers t = MakeTubeWithOutliers(12, seed);
    const std::size_t n = t.cloud.size() / 3;
    const auto k = static_cast<std::uint32_t>(std::ceil(std::sqrt(double(n))));
    const Octree tree = Build(t.cloud, k);
    const std::uint32_t min_neighbors = std::max<std::uint32_t>(4, k / 8);  // skeletonize's default
    auto stray = FindStrayPoints(tree, View(t.cloud), min_neighbors, nullptr);
    ASSERT_TRUE(stray.ok()) << stray.status();
    ASSERT_EQ(stray->size(), n);
    std::size_t surface_flagged = 0;
    for (std::size_t i = 0; i < t.surface; ++i) surface_flagged += (*stray)[i] != 0;
    for (std::size_t i = t.surface; i < n; ++i) EXPECT_TRUE((*stray)[i]) << "outlier " << i - t.surface;
    EXPECT_EQ(surface_flagged, 0u);
  }
}

TEST(FindStrayPoints, ThresholdCountsThePointItself) {
  // A dense blob and a pair of points far away: the pair survives a threshold
  // of 2 (each has itself and the other) and is flagged at 3.
  // 20000 blob points with K = 400: about 10 points per filter voxel, so no
  // blob point (not even at a corner of the blob) has fewer than 3 around it.
  Cloud cloud = testing_util::UniformCloud(20000, 9, 0, 1);
  cloud.insert(cloud.end(), {10.f, 10.f, 10.f, 10.f, 10.f, 10.0001f});
  const Octree tree = Build(cloud, 400);
  for (std::uint32_t threshold : {2u, 3u}) {
    auto stray = FindStrayPoints(tree, View(cloud), threshold, nullptr);
    ASSERT_TRUE(stray.ok());
    EXPECT_EQ(bool((*stray)[20000]), threshold == 3);
    EXPECT_EQ(bool((*stray)[20001]), threshold == 3);
    EXPECT_EQ(std::count(stray->begin(), stray->begin() + 20000, 1), 0);
  }
  // Threshold 1: nothing is stray.
  auto none = FindStrayPoints(tree, View(cloud), 1, nullptr);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(std::count(none->begin(), none->end(), 1), 0);
}

TEST(FindStrayPoints, Cancelled) {
  const Cloud cloud = testing_util::UniformCloud(1000, 2);
  const Octree tree = Build(cloud, 32);
  RunControl control;
  control.Cancel();
  EXPECT_EQ(FindStrayPoints(tree, View(cloud), 4, &control).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ogskel
