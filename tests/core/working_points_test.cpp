// Working points (working_points.h): whole clouds up to max_working_points
// distinct points, larger ones reduced to local runs of at most
// reduced_working_points samples; a partition of the points, weights and
// centroids, independent of the input order.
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

WorkingPoints Sample(const Octree& tree, const Cloud& cloud, std::uint32_t cap, std::uint32_t reduced = 0) {
  SamplingOptions o;
  o.max_working_points = cap;
  if (reduced) o.reduced_working_points = reduced;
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

std::uint64_t CellOf(const Octree& tree, std::size_t sorted, int depth) {
  return tree.sorted_codes[sorted] >> (3 * (kMaxOctreeDepth - depth));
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
      if (CellsAtDepth(tree, kMaxOctreeDepth) > cap) {
        // Reduced: at most reduced_working_points (here more than the cap,
        // so the cap) and not far below it. An atom far heavier than one
        // sample's share (a dense cluster's centre) takes several shares, so
        // the clustered cloud gets about half.
        EXPECT_GE(w.size(), 2 * cap / 5);
        const WorkingPoints fewer = Sample(tree, c.cloud, cap, cap / 2);
        EXPECT_LE(fewer.size(), cap / 2);
        EXPECT_GE(fewer.size(), cap / 5);
      }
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
      for (std::size_t s = 0; s < w.size(); ++s) {
        ASSERT_LT(w.first[s], w.first[s + 1]) << "sample " << s << " is empty";
        EXPECT_EQ(w.weight[s], double(w.first[s + 1] - w.first[s]));
        total += w.weight[s];
        // A sample never splits a cell of depth w.depth (a distinct point,
        // or an atom of a reduced cloud).
        if (s > 0) {
          EXPECT_NE(CellOf(tree, w.first[s] - 1, w.depth), CellOf(tree, w.first[s], w.depth)) << "sample " << s;
        }
        // Position: the centroid of the points of the cell of depth w.depth
        // that holds most of the sample's points, the first of equal ones
        // (for whole clouds, all of the sample's points).
        std::uint64_t cell = 0;
        std::size_t most = 0;
        for (std::uint32_t k = w.first[s]; k < w.first[s + 1];) {
          std::uint32_t e = k + 1;
          while (e < w.first[s + 1] && CellOf(tree, e, w.depth) == CellOf(tree, k, w.depth)) ++e;
          if (e - k > most) {
            most = e - k;
            cell = CellOf(tree, k, w.depth);
          }
          k = e;
        }
        double sum[3] = {0, 0, 0};
        double count = 0;
        for (std::uint32_t k = w.first[s]; k < w.first[s + 1]; ++k) {
          if (CellOf(tree, k, w.depth) != cell) continue;
          const float* p = View(c.cloud).point(tree.sorted_points[k]);
          for (int a = 0; a < 3; ++a) sum[a] += p[a];
          ++count;
        }
        if (w.depth == kMaxOctreeDepth) {
          EXPECT_EQ(count, w.weight[s]);
        }
        for (int a = 0; a < 3; ++a) {
          const double want = sum[a] / count;
          EXPECT_NEAR(w.position[s][a], want, 1e-9 * (1 + std::abs(want)));
        }
      }
      EXPECT_EQ(total, double(n));
    }
  }
}

TEST(WorkingPoints, ReducedCloudsComeFromCellsOneLevelFinerThanTheSampleCount) {
  for (const CloudCase& c : Clouds()) {
    SCOPED_TRACE(c.name);
    const Octree tree = testing_util::SortOctree(View(c.cloud));
    for (std::uint32_t cap : {64u, 500u, 4096u, 65536u}) {
      SCOPED_TRACE("cap " + std::to_string(cap));
      const WorkingPoints w = Sample(tree, c.cloud, cap);
      if (CellsAtDepth(tree, kMaxOctreeDepth) <= cap) {
        EXPECT_EQ(w.depth, kMaxOctreeDepth);
        EXPECT_EQ(w.size(), CellsAtDepth(tree, kMaxOctreeDepth));
        continue;
      }
      // The atoms: more of them than samples, a level coarser no more.
      EXPECT_GT(CellsAtDepth(tree, w.depth), cap);
      EXPECT_LE(CellsAtDepth(tree, w.depth - 1), cap);
    }
  }
}

// Stray points fill an octree cell each while the surface's points share
// theirs; reduced clouds give out samples by point count, so stray points
// do not take the samples' share the centroids of cells would give them.
TEST(WorkingPoints, StrayPointsGetSamplesByTheirPointCount) {
  synthetic::ScanOptions so;
  so.points = 60000;
  so.outliers = 0.02;  // the last 1200 points
  so.seed = 40;
  const Cloud cloud = synthetic::GenerateScan(synthetic::Shape::kRing, so).xyz;
  const std::size_t surface = so.points;
  const Octree tree = testing_util::SortOctree(View(cloud));
  const WorkingPoints w = Sample(tree, cloud, 8192, 5000);
  ASSERT_GT(w.size(), 4000u);
  // Samples whose points are all stray, and how many cells of the level one
  // coarser than the atoms (the deepest with no more cells than samples,
  // whose centroids the release before used) hold only stray points.
  std::size_t stray_samples = 0;
  for (std::size_t s = 0; s < w.size(); ++s) {
    bool all = true;
    for (std::uint32_t k = w.first[s]; k < w.first[s + 1] && all; ++k) all = tree.sorted_points[k] >= surface;
    stray_samples += all;
  }
  std::set<std::uint64_t> surface_cells, stray_cells;
  for (std::size_t k = 0; k < tree.sorted_codes.size(); ++k) {
    (tree.sorted_points[k] < surface ? surface_cells : stray_cells).insert(CellOf(tree, k, w.depth - 1));
  }
  std::size_t stray_only_cells = 0;
  for (std::uint64_t cell : stray_cells) stray_only_cells += !surface_cells.count(cell);
  const double share_of_points = double(cloud.size() / 3 - surface) / double(cloud.size() / 3);
  const double share_of_cells = double(stray_only_cells) / double(stray_only_cells + surface_cells.size());
  const double share_of_samples = double(stray_samples) / double(w.size());
  EXPECT_GT(share_of_cells, 4 * share_of_points) << "the case no longer shows the problem";
  EXPECT_LT(share_of_samples, 2 * share_of_points) << stray_samples << " of " << w.size();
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
