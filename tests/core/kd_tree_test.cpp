// KdTree (a private helper of the core, core/src/kd_tree.h): AnyWithin
// answers "is some point within r?" exactly as the nearest point's distance
// would, including at r equal to that distance.
#include "kd_tree.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace ogskel {
namespace {

using Point = KdTree::Point;

TEST(KdTree, AnyWithinAgreesWithTheNearestPointsDistance) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Point> points;
  for (int i = 0; i < 2000; ++i) points.push_back({u(rng), u(rng), 0.1 * u(rng)});
  const KdTree tree(points);
  int inside = 0, outside = 0;
  for (int t = 0; t < 3000; ++t) {
    const Point q{1.5 * u(rng), 1.5 * u(rng), u(rng)};
    const double d = std::sqrt(tree.NearestOne(q, std::numeric_limits<std::uint32_t>::max()).first);
    // At the nearest distance itself, just below it and around it.
    ASSERT_TRUE(tree.AnyWithin(q, d)) << t;
    ASSERT_FALSE(tree.AnyWithin(q, std::nextafter(d, 0.0))) << t;
    const double r = 0.05 + 0.3 * (u(rng) + 1);
    const bool any = tree.AnyWithin(q, r);
    ASSERT_EQ(any, d <= r) << t;
    (any ? inside : outside) += 1;
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 100);
  EXPECT_FALSE(KdTree(std::vector<Point>{}).AnyWithin({0, 0, 0}, 1));
  EXPECT_FALSE(tree.AnyWithin(points[0], -1));
}

}  // namespace
}  // namespace ogskel
