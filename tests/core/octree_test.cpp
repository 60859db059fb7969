// Octree (BuildOctree, FindLeaf, MortonEncode): structural properties on
// random clouds.
#include "ogskel/core/octree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

using testing_util::Cloud;
using testing_util::View;

std::uint64_t NaiveMorton(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  std::uint64_t code = 0;
  for (int bit = 0; bit < 21; ++bit) {
    code |= std::uint64_t((x >> bit) & 1) << (3 * bit);
    code |= std::uint64_t((y >> bit) & 1) << (3 * bit + 1);
    code |= std::uint64_t((z >> bit) & 1) << (3 * bit + 2);
  }
  return code;
}

std::uint64_t CellsBelow(const OctreeLeaf& leaf) {
  return std::uint64_t{1} << (3 * (kMaxOctreeDepth - int(leaf.depth)));
}

// Every structural property of an octree of `cloud` built with (k, max_depth).
void CheckOctree(const Octree& tree, const Cloud& cloud, std::uint32_t k, int max_depth) {
  const std::size_t n = cloud.size() / 3;
  SCOPED_TRACE("n=" + std::to_string(n) + " K=" + std::to_string(k) +
               " max_depth=" + std::to_string(max_depth));
  ASSERT_GT(tree.cube_size, 0);
  ASSERT_EQ(tree.sorted_points.size(), n);
  ASSERT_EQ(tree.sorted_codes.size(), n);
  // sorted_points is a permutation.
  std::vector<char> seen(n, 0);
  for (std::uint32_t i : tree.sorted_points) {
    ASSERT_LT(i, n);
    ASSERT_FALSE(seen[i]) << "point " << i << " appears twice";
    seen[i] = 1;
  }
  // The bounding cube holds every point.
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_GE(double(cloud[3 * i + a]), tree.origin[a]);
      ASSERT_LE(double(cloud[3 * i + a]), tree.origin[a] + tree.cube_size);
    }
  }
  ASSERT_FALSE(tree.leaves.empty());
  // Leaves partition [0, n) in order, are non-empty, in increasing Morton
  // order and do not overlap.
  std::uint32_t expected_begin = 0;
  std::uint32_t deepest = 0;
  for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
    const OctreeLeaf& leaf = tree.leaves[li];
    SCOPED_TRACE("leaf " + std::to_string(li));
    ASSERT_EQ(leaf.begin, expected_begin);
    ASSERT_GT(leaf.end, leaf.begin);
    expected_begin = leaf.end;
    ASSERT_LE(int(leaf.depth), max_depth);
    deepest = std::max(deepest, leaf.depth);
    if (int(leaf.depth) < max_depth) {
      EXPECT_LE(leaf.size(), k) << "leaf above max_depth holds more than K points";
    }
    // corner and morton agree, and the cell is aligned to its span.
    EXPECT_EQ(MortonEncode(leaf.corner[0], leaf.corner[1], leaf.corner[2]), leaf.morton);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(leaf.corner[a] % leaf.span(), 0u);
    EXPECT_EQ(leaf.morton % CellsBelow(leaf), 0u);
    if (li + 1 < tree.leaves.size()) {
      ASSERT_LE(leaf.morton + CellsBelow(leaf), tree.leaves[li + 1].morton)
          << "leaves out of Morton order or overlapping";
    }
    // The split was needed: the parent cell held more than K points.
    if (leaf.depth > 0) {
      const int shift = 3 * (kMaxOctreeDepth - int(leaf.depth) + 1);
      const std::uint64_t parent = leaf.morton >> shift;
      const auto lo = std::lower_bound(tree.sorted_codes.begin(), tree.sorted_codes.end(),
                                       parent << shift);
      const auto hi = std::lower_bound(tree.sorted_codes.begin(), tree.sorted_codes.end(),
                                       (parent + 1) << shift);
      EXPECT_GT(std::uint64_t(hi - lo), k) << "leaf split although its parent held <= K points";
    }
    // Each point lies in its leaf: by code and geometrically.
    const double unit = tree.unit();
    const double eps = 1e-9 * tree.cube_size;
    for (std::uint32_t s = leaf.begin; s < leaf.end; ++s) {
      const std::uint64_t code = tree.sorted_codes[s];
      ASSERT_GE(code, leaf.morton);
      ASSERT_LT(code - leaf.morton, CellsBelow(leaf));
      if (s > 0) {
        ASSERT_LE(tree.sorted_codes[s - 1], code);
      }
      const std::uint32_t p = tree.sorted_points[s];
      for (int a = 0; a < 3; ++a) {
        const double lo_a = tree.origin[a] + double(leaf.corner[a]) * unit;
        const double hi_a = lo_a + double(leaf.span()) * unit;
        const double v = cloud[3 * p + a];
        ASSERT_GE(v, lo_a - eps) << "point " << p << " axis " << a;
        ASSERT_LE(v, hi_a + eps) << "point " << p << " axis " << a;
      }
    }
  }
  EXPECT_EQ(expected_begin, n);
  EXPECT_EQ(tree.deepest, deepest);
}

Octree Build(const Cloud& cloud, std::uint32_t k, int max_depth = 20) {
  OctreeOptions options;
  options.max_points_per_leaf = k;
  options.max_depth = max_depth;
  auto tree = BuildOctree(View(cloud), options, nullptr);
  EXPECT_TRUE(tree.ok()) << tree.status();
  return tree.ok() ? *std::move(tree) : Octree{};
}

struct CloudCase {
  std::string name;
  Cloud cloud;
};

std::vector<CloudCase> RandomClouds() {
  std::vector<CloudCase> cases;
  cases.push_back({"uniform", testing_util::UniformCloud(5000, 11)});
  cases.push_back({"uniform_offset", testing_util::UniformCloud(3000, 12, 1e5, 1e5 + 3)});
  cases.push_back({"clustered", testing_util::ClusteredCloud(6000, 13)});
  cases.push_back({"duplicates", testing_util::DuplicatesCloud(400, 30, 14)});
  cases.push_back({"one", testing_util::UniformCloud(1, 15)});
  cases.push_back({"two", testing_util::UniformCloud(2, 16)});
  cases.push_back({"three", testing_util::UniformCloud(3, 17)});
  cases.push_back({"flat", [] {
                     Cloud c = testing_util::UniformCloud(2000, 18);
                     for (std::size_t i = 2; i < c.size(); i += 3) c[i] = 0.25f;
                     return c;
                   }()});
  return cases;
}

TEST(Octree, StructuralPropertiesOnRandomClouds) {
  for (const CloudCase& c : RandomClouds()) {
    SCOPED_TRACE(c.name);
    for (std::uint32_t k : {1u, 3u, 16u, 100u}) {
      for (int max_depth : {20, 6, 1}) {
        const Octree tree = Build(c.cloud, k, max_depth);
        CheckOctree(tree, c.cloud, k, max_depth);
      }
    }
  }
}

TEST(Octree, KAtLeastNGivesOneRootLeaf) {
  const Cloud cloud = testing_util::UniformCloud(100, 3);
  const Octree tree = Build(cloud, 100);
  ASSERT_EQ(tree.leaves.size(), 1u);
  EXPECT_EQ(tree.leaves[0].depth, 0u);
  EXPECT_EQ(tree.leaves[0].size(), 100u);
  const Octree split = Build(cloud, 99);
  EXPECT_GT(split.leaves.size(), 1u);
}

TEST(Octree, EffectiveKIsCeilSqrtNWhenZero) {
  OctreeOptions automatic;  // max_points_per_leaf = 0
  EXPECT_EQ(automatic.max_points_per_leaf, 0u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 0), 1u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 1), 1u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 2), 2u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 16), 4u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 17), 5u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 16000), 127u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 20000), 142u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(automatic, 1000000), 1000u);
  OctreeOptions explicit_k;
  explicit_k.max_points_per_leaf = 37;
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(explicit_k, 20000), 37u);
  EXPECT_EQ(EffectiveMaxPointsPerLeaf(explicit_k, 5), 37u);
}

TEST(Octree, ZeroKBuildsThePapersOctree) {
  for (const CloudCase& c : RandomClouds()) {
    SCOPED_TRACE(c.name);
    const std::size_t n = c.cloud.size() / 3;
    const std::uint32_t k = EffectiveMaxPointsPerLeaf(OctreeOptions{}, n);
    const Octree automatic = Build(c.cloud, 0);
    const Octree explicit_k = Build(c.cloud, k);
    CheckOctree(automatic, c.cloud, k, 20);
    EXPECT_EQ(automatic.sorted_points, explicit_k.sorted_points);
    ASSERT_EQ(automatic.leaves.size(), explicit_k.leaves.size());
    for (std::size_t i = 0; i < automatic.leaves.size(); ++i) {
      EXPECT_EQ(automatic.leaves[i].morton, explicit_k.leaves[i].morton);
      EXPECT_EQ(automatic.leaves[i].depth, explicit_k.leaves[i].depth);
      EXPECT_EQ(automatic.leaves[i].begin, explicit_k.leaves[i].begin);
      EXPECT_EQ(automatic.leaves[i].end, explicit_k.leaves[i].end);
    }
  }
}

TEST(Octree, AllEqualPointsStopAtMaxDepth) {
  Cloud cloud;
  for (int i = 0; i < 1000; ++i) cloud.insert(cloud.end(), {1.5f, -2.0f, 3.0f});
  for (int max_depth : {20, 7, 1}) {
    const Octree tree = Build(cloud, 10, max_depth);
    ASSERT_EQ(tree.leaves.size(), 1u);
    EXPECT_EQ(int(tree.leaves[0].depth), max_depth);
    EXPECT_EQ(tree.leaves[0].size(), 1000u);
    EXPECT_GT(tree.cube_size, 0);
    CheckOctree(tree, cloud, 10, max_depth);
  }
}

TEST(Octree, AllEqualPointsFarFromOrigin) {
  Cloud cloud;
  for (int i = 0; i < 50; ++i) cloud.insert(cloud.end(), {-3e7f, 2e7f, 1e-3f});
  const Octree tree = Build(cloud, 1);
  ASSERT_EQ(tree.leaves.size(), 1u);
  EXPECT_EQ(tree.leaves[0].depth, 20u);
  CheckOctree(tree, cloud, 1, 20);
}

TEST(Octree, DuplicatesAreSplitApartFromDistinctNeighbours) {
  // 200 copies of one point next to 10 distinct points, K = 5: the copies end
  // at max_depth in one leaf, the others in leaves of at most 5.
  Cloud cloud = testing_util::UniformCloud(10, 5);
  for (int i = 0; i < 200; ++i) cloud.insert(cloud.end(), {0.1f, 0.2f, 0.3f});
  const Octree tree = Build(cloud, 5, 12);
  CheckOctree(tree, cloud, 5, 12);
  std::size_t big = 0;
  for (const OctreeLeaf& leaf : tree.leaves) {
    if (leaf.size() > 5) {
      ++big;
      EXPECT_EQ(leaf.depth, 12u);
      EXPECT_GE(leaf.size(), 200u);
    }
  }
  EXPECT_EQ(big, 1u);
}

TEST(Octree, FindLeafAgreesWithBruteForce) {
  for (const CloudCase& c : RandomClouds()) {
    SCOPED_TRACE(c.name);
    const Octree tree = Build(c.cloud, 4);
    auto brute = [&](const std::array<std::int64_t, 3>& cell) -> std::int64_t {
      for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
        const OctreeLeaf& leaf = tree.leaves[li];
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
          inside = inside && cell[a] >= std::int64_t(leaf.corner[a]) &&
                   cell[a] < std::int64_t(leaf.corner[a]) + std::int64_t(leaf.span());
        }
        if (inside) return std::int64_t(li);
      }
      return -1;
    };
    std::mt19937_64 rng(99);
    constexpr std::int64_t kGrid = std::int64_t{1} << kMaxOctreeDepth;
    std::uniform_int_distribution<std::int64_t> any(-2, kGrid + 1);
    std::vector<std::array<std::int64_t, 3>> probes;
    for (int i = 0; i < 300; ++i) probes.push_back({any(rng), any(rng), any(rng)});
    // Cells near leaves: corners, last cells, and just outside them.
    std::uniform_int_distribution<std::size_t> pick(0, tree.leaves.size() - 1);
    for (int i = 0; i < 300; ++i) {
      const OctreeLeaf& leaf = tree.leaves[pick(rng)];
      const std::int64_t s = leaf.span();
      std::uniform_int_distribution<std::int64_t> off(-1, s);
      probes.push_back({std::int64_t(leaf.corner[0]) + off(rng), std::int64_t(leaf.corner[1]) + off(rng),
                        std::int64_t(leaf.corner[2]) + off(rng)});
    }
    probes.push_back({-1, 0, 0});
    probes.push_back({0, 0, kGrid});
    probes.push_back({kGrid - 1, kGrid - 1, kGrid - 1});
    probes.push_back({0, 0, 0});
    std::size_t hits = 0;
    for (const auto& cell : probes) {
      const std::int64_t expected = brute(cell);
      hits += expected >= 0;
      ASSERT_EQ(tree.FindLeaf(cell), expected)
          << "cell " << cell[0] << " " << cell[1] << " " << cell[2];
    }
    EXPECT_GT(hits, 0u);
  }
}

TEST(Octree, MortonEncodeInterleavesBitsXLowest) {
  EXPECT_EQ(MortonEncode(0, 0, 0), 0u);
  EXPECT_EQ(MortonEncode(1, 0, 0), 1u);
  EXPECT_EQ(MortonEncode(0, 1, 0), 2u);
  EXPECT_EQ(MortonEncode(0, 0, 1), 4u);
  EXPECT_EQ(MortonEncode(2, 0, 0), 8u);
  EXPECT_EQ(MortonEncode(3, 1, 0), 0b1011u);
  EXPECT_EQ(MortonEncode(0, 0, 1u << 20), std::uint64_t{1} << 62);
  EXPECT_EQ(MortonEncode((1u << 21) - 1, (1u << 21) - 1, (1u << 21) - 1),
            (std::uint64_t{1} << 63) - 1);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::uint32_t> coord(0, (1u << 21) - 1);
  for (int i = 0; i < 2000; ++i) {
    const std::uint32_t x = coord(rng), y = coord(rng), z = coord(rng);
    ASSERT_EQ(MortonEncode(x, y, z), NaiveMorton(x, y, z)) << x << " " << y << " " << z;
  }
}

// The sort orders by the codes' top bits, then runs of equal top bits by the
// whole code: a cluster far smaller than the cells those bits resolve (2,000
// points within 1e-5 of a unit cube's centre, finest cells of 1e-6, so about
// 1,000 of them) must still come out in full code order, and points of one
// finest cell by coordinates.
TEST(Octree, CodesAreSortedToTheFinestCellInsideATinyCluster) {
  Cloud cloud = {0, 0, 0, 1, 1, 1};
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> near(-5e-6f, 5e-6f);
  for (int i = 0; i < 2000; ++i) {
    for (int a = 0; a < 3; ++a) cloud.push_back(0.5f + near(rng));
  }
  // Exact duplicates, so that some finest cells hold several points.
  for (int i = 0; i < 50; ++i) {
    for (int a = 0; a < 3; ++a) cloud.push_back(cloud[3 * (2 + 3 * i) + a]);
  }
  const std::size_t n = cloud.size() / 3;
  const Cloud shuffled = testing_util::Shuffled(cloud, 11);
  const Octree tree = Build(shuffled, static_cast<std::uint32_t>(n));
  ASSERT_EQ(tree.sorted_codes.size(), n);
  ASSERT_TRUE(std::is_sorted(tree.sorted_codes.begin(), tree.sorted_codes.end()));
  const double scale = 1 / tree.unit();
  std::size_t distinct = 1;
  for (std::size_t k = 0; k < n; ++k) {
    const float* p = &shuffled[3 * tree.sorted_points[k]];
    std::uint32_t q[3];
    for (int a = 0; a < 3; ++a) q[a] = static_cast<std::uint32_t>(std::floor((double(p[a]) - tree.origin[a]) * scale));
    ASSERT_EQ(tree.sorted_codes[k], MortonEncode(q[0], q[1], q[2])) << k;
    if (k == 0) continue;
    distinct += tree.sorted_codes[k] != tree.sorted_codes[k - 1];
    if (tree.sorted_codes[k] == tree.sorted_codes[k - 1]) {
      const float* prev = &shuffled[3 * tree.sorted_points[k - 1]];
      EXPECT_FALSE(std::lexicographical_compare(p, p + 3, prev, prev + 3)) << k;
    }
  }
  // The cluster spans many finest cells, not one.
  EXPECT_GT(distinct, 500u);
}

TEST(Octree, InputOrderDoesNotChangeLeaves) {
  for (const CloudCase& c : RandomClouds()) {
    SCOPED_TRACE(c.name);
    const std::size_t n = c.cloud.size() / 3;
    const Cloud shuffled = testing_util::Shuffled(c.cloud, 2024);
    for (std::uint32_t k : {1u, 7u}) {
      const Octree a = Build(c.cloud, k);
      const Octree b = Build(shuffled, k);
      EXPECT_EQ(a.origin, b.origin);
      EXPECT_EQ(a.cube_size, b.cube_size);
      ASSERT_EQ(a.leaves.size(), b.leaves.size());
      ASSERT_EQ(a.sorted_codes, b.sorted_codes);
      for (std::size_t li = 0; li < a.leaves.size(); ++li) {
        const OctreeLeaf &la = a.leaves[li], &lb = b.leaves[li];
        ASSERT_EQ(la.morton, lb.morton);
        ASSERT_EQ(la.depth, lb.depth);
        ASSERT_EQ(la.corner, lb.corner);
        ASSERT_EQ(la.begin, lb.begin);
        ASSERT_EQ(la.end, lb.end);
        auto points_of = [](const Octree& t, const Cloud& cl, const OctreeLeaf& l) {
          std::vector<std::array<float, 3>> pts;
          for (std::uint32_t s = l.begin; s < l.end; ++s) {
            const std::uint32_t p = t.sorted_points[s];
            pts.push_back({cl[3 * p], cl[3 * p + 1], cl[3 * p + 2]});
          }
          return pts;
        };
        // Documented: points in one finest cell are ordered by coordinates,
        // so even the order within a leaf is the same.
        const auto pa = points_of(a, c.cloud, la);
        const auto pb = points_of(b, shuffled, lb);
        ASSERT_EQ(pa, pb) << "leaf " << li;
      }
      EXPECT_EQ(a.deepest, b.deepest);
      EXPECT_EQ(a.sorted_points.size(), n);
    }
  }
}

TEST(Octree, CancelledBeforeStart) {
  const Cloud cloud = testing_util::UniformCloud(1000, 1);
  RunControl control;
  control.Cancel();
  auto tree = BuildOctree(View(cloud), OctreeOptions{4, 20}, &control);
  EXPECT_EQ(tree.status().code(), absl::StatusCode::kCancelled);
  RunControl fresh;
  EXPECT_TRUE(BuildOctree(View(cloud), OctreeOptions{4, 20}, &fresh).ok());
}

TEST(Octree, EmptyCloudIsInvalid) {
  auto tree = BuildOctree({nullptr, 0}, OctreeOptions{}, nullptr);
  EXPECT_EQ(tree.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ogskel
