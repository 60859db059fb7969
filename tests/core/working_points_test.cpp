// Working points (working_points.h): at most max_working_points samples, a
// partition of the points into octree cells of one depth (the deepest under
// the cap), weights and centroids, independent of the input order.
#include "ogskel/core/working_points.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/synthetic/shapes.h"
#include "stage_util.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

using testing_util::Cloud;
using testing_util::View;

struct CloudCase {
  std::string name;
  Cloud cloud;
};

std::vector<CloudCase> Clouds() {
  std::vector<CloudCase> cases;
  cases.push_back({"uniform", testing_util::UniformCloud(5000, 31)});
  cases.push_back({"uniform_offset", testing_util::UniformCloud(3000, 32, 1e5, 1e5 + 3)});
  cases.push_back({"clustered", testing_util::ClusteredCloud(6000, 33)});
  cases.push_back({"duplicates", testing_util::DuplicatesCloud(400, 30, 34)});
  synthetic::ScanOptions so;
  so.points = 20000;
  so.seed = 35;
  cases.push_back({"tree_scan", synthetic::GenerateScan(synthetic::Shape::kTree, so).xyz});
  cases.push_back({"one", testing_util::UniformCloud(1, 36)});
  return cases;
}

WorkingPoints Sample(const Octree& tree, const Cloud& cloud, std::uint32_t cap) {
  SamplingOptions o;
  o.max_working_points = cap;
  auto w = SampleCloud(tree, View(cloud), o, nullptr);
  EXPECT_TRUE(w.ok()) << w.status();
  return w.ok() ? *std::move(w) : WorkingPoints{};
}

// Number of distinct octree cells at `depth` holding points.
std::size_t CellsAtDepth(const Octree& tree, int depth) {
  std::set<std::uint64_t> cells;
  for (std::uint64_t c : tree.sorted_codes) cells.insert(c >> (3 * (kMaxOctreeDepth - depth)));
  return cells.size();
}

TEST(WorkingPoints, NeverMoreSamplesThanTheCap) {
  for (const CloudCase& c : Clouds()) {
    SCOPED_TRACE(c.name);
    const Octree tree = testing_util::SortOctree(View(c.cloud));
    for (std::uint32_t cap : {64u, 100u, 777u, 4096u, 65536u}) {
      SCOPED_TRACE("cap " + std::to_string(cap));
      const WorkingPoints w = Sample(tree, c.cloud, cap);
      EXPECT_GE(w.size(), 1u);
      EXPECT_LE(w.size(), cap);
    }
  }
}

TEST(WorkingPoints, EveryPointInExactlyOneSampleAndWeightsSumToN) {
  for (const CloudCase& c : Clouds()) {
    SCOPED_TRACE(c.name);
    const std::size_t n = c.cloud.size() / 3;
    const Octree tree = testing_util::SortOctree(View(c.cloud));
    for (std::uint32_t cap : {64u, 1000u, 65536u}) {
      SCOPED_TRACE("cap " + std::to_string(cap));
      const WorkingPoints w = Sample(tree, c.cloud, cap);
      ASSERT_EQ(w.weight.size(), w.size());
      ASSERT_EQ(w.first.size(), w.size() + 1);
      // The ranges first[s] .. first[s+1] of sorted_points tile [0, n): each
      // input point (sorted_points is a permutation) is in one sample.
      EXPECT_EQ(w.first.front(), 0u);
      EXPECT_EQ(w.first.back(), n);
      double total = 0;
      const int shift = 3 * (kMaxOctreeDepth - w.depth);
      for (std::size_t s = 0; s < w.size(); ++s) {
        ASSERT_LT(w.first[s], w.first[s + 1]) << "sample " << s << " is empty";
        EXPECT_EQ(w.weight[s], double(w.first[s + 1] - w.first[s]));
        total += w.weight[s];
        // One cell of depth w.depth per sample, a different one for each.
        const std::uint64_t cell = tree.sorted_codes[w.first[s]] >> shift;
        for (std::uint32_t k = w.first[s]; k < w.first[s + 1]; ++k) {
          ASSERT_EQ(tree.sorted_codes[k] >> shift, cell) << "sample " << s;
        }
        if (s > 0) {
          EXPECT_NE(tree.sorted_codes[w.first[s] - 1] >> shift, cell) << "sample " << s;
        }
        // Position: the centroid of its points.
        double sum[3] = {0, 0, 0};
        for (std::uint32_t k = w.first[s]; k < w.first[s + 1]; ++k) {
          const float* p = View(c.cloud).point(tree.sorted_points[k]);
          for (int a = 0; a < 3; ++a) sum[a] += p[a];
        }
        for (int a = 0; a < 3; ++a) {
          const double want = sum[a] / w.weight[s];
          EXPECT_NEAR(w.position[s][a], want, 1e-9 * (1 + std::abs(want)));
        }
      }
      EXPECT_EQ(total, double(n));
    }
  }
}

TEST(WorkingPoints, DepthIsTheDeepestLevelUnderTheCap) {
  for (const CloudCase& c : Clouds()) {
    SCOPED_TRACE(c.name);
    const Octree tree = testing_util::SortOctree(View(c.cloud));
    for (std::uint32_t cap : {64u, 500u, 4096u, 65536u}) {
      SCOPED_TRACE("cap " + std::to_string(cap));
      const WorkingPoints w = Sample(tree, c.cloud, cap);
      EXPECT_EQ(w.size(), CellsAtDepth(tree, w.depth));
      if (w.depth < kMaxOctreeDepth) {
        EXPECT_GT(CellsAtDepth(tree, w.depth + 1), cap) << "depth " << w.depth;
      }
    }
  }
}

TEST(WorkingPoints, UnderTheCapDistinctPointsAreTheirOwnSamples) {
  // 400 distinct points, each repeated 1..30 times: below the cap, duplicates
  // become one weighted sample and everything else is used as it is.
  const Cloud cloud = testing_util::DuplicatesCloud(400, 30, 37);
  const Octree tree = testing_util::SortOctree(View(cloud));
  const WorkingPoints w = Sample(tree, cloud, 65536);
  EXPECT_EQ(w.depth, kMaxOctreeDepth);
  ASSERT_EQ(w.size(), 400u);
  for (std::size_t s = 0; s < w.size(); ++s) {
    const float* p = View(cloud).point(tree.sorted_points[w.first[s]]);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(w.position[s][a], double(p[a]));
  }
}

TEST(WorkingPoints, IndependentOfTheInputOrder) {
  for (const CloudCase& c : Clouds()) {
    SCOPED_TRACE(c.name);
    const Cloud shuffled = testing_util::Shuffled(c.cloud, 38);
    const Octree ta = testing_util::SortOctree(View(c.cloud));
    const Octree tb = testing_util::SortOctree(View(shuffled));
    for (std::uint32_t cap : {64u, 2000u, 65536u}) {
      const WorkingPoints a = Sample(ta, c.cloud, cap);
      const WorkingPoints b = Sample(tb, shuffled, cap);
      EXPECT_EQ(a.depth, b.depth);
      EXPECT_EQ(a.position, b.position);  // bit-exact
      EXPECT_EQ(a.weight, b.weight);
      EXPECT_EQ(a.first, b.first);
    }
  }
}

TEST(WorkingPoints, AllPointsEqualGiveOneSample) {
  Cloud cloud;
  for (int i = 0; i < 300; ++i) cloud.insert(cloud.end(), {2.f, -1.f, 7.f});
  const Octree tree = testing_util::SortOctree(View(cloud));
  const WorkingPoints w = Sample(tree, cloud, 64);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w.weight[0], 300);
  EXPECT_EQ(w.position[0], (std::array<double, 3>{2, -1, 7}));
}

TEST(WorkingPoints, Cancelled) {
  const Cloud cloud = testing_util::UniformCloud(3000, 39);
  const Octree tree = testing_util::SortOctree(View(cloud));
  RunControl control;
  control.Cancel();
  EXPECT_EQ(SampleCloud(tree, View(cloud), SamplingOptions{}, &control).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ogskel
