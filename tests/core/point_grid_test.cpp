// PointGrid (a private helper of the core, core/src/point_grid.h): its
// k-nearest and radius queries against brute force, with and without the
// block of the query's cell, on clouds with clusters and duplicates.
#include "point_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace ogskel {
namespace {

using Point = PointGrid::Point;
using Neighbor = PointGrid::Neighbor;

// A sphere's surface with a dense cluster and exact duplicates: cells hold
// from none to hundreds of points.
std::vector<Point> MixedCloud() {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0, 1);
  std::vector<Point> out;
  for (int i = 0; i < 3000; ++i) {
    Point p{normal(rng), normal(rng), normal(rng)};
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (double& c : p) c /= r;
    out.push_back(p);
  }
  std::uniform_real_distribution<double> tiny(-0.01, 0.01);
  for (int i = 0; i < 300; ++i) out.push_back({1 + tiny(rng), tiny(rng), tiny(rng)});
  for (int i = 0; i < 40; ++i) out.push_back(out[7 * i]);
  return out;
}

double Distance2(const Point& a, const Point& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

std::vector<Neighbor> BruteNearest(const std::vector<Point>& points, const Point& q, std::size_t k) {
  std::vector<Neighbor> all;
  for (std::uint32_t i = 0; i < points.size(); ++i) all.push_back({Distance2(points[i], q), i});
  std::sort(all.begin(), all.end());
  all.resize(std::min(k, all.size()));
  return all;
}

// Each cell's points, queried with the cell's block and without, find the
// same k nearest as brute force (ties by index) whenever the grid says it is
// certain, and the two agree on when that is; so does the k-th distance
// (KthNearestDistance2), with the same k indices in the same order. A cell
// wider than the k-th neighbour's distance is certain for nearly every query.
TEST(PointGrid, NearestAgreesWithBruteForceWithAndWithoutTheBlock) {
  const std::vector<Point> points = MixedCloud();
  for (double cell : {0.02, 0.06, 0.3}) {
    SCOPED_TRACE("cell " + std::to_string(cell));
    const PointGrid grid(points, cell);
    std::size_t certain = 0, queried = 0;
    std::vector<Neighbor> with, without;
    PointGrid::Block around;
    for (std::size_t c = 0; c < grid.CellCount(); ++c) {
      grid.Around(c, &around);
      for (auto [it, end] = grid.Points(c); it != end; ++it) {
        if (*it % 3 != 0) continue;  // a third of the points keeps brute force quick
        const Point& q = points[*it];
        for (std::size_t k : {1u, 9u, 30u}) {
          ++queried;
          const bool a = grid.Nearest(q, k, 2, &with, &around);
          const bool b = grid.Nearest(q, k, 2, &without);
          ASSERT_EQ(a, b) << *it;
          double kth = -1, kth_with_ids = -1;
          std::vector<std::uint32_t> ids(k, 0xffffffffu);
          ASSERT_EQ(grid.KthNearestDistance2(q, k, 2, &kth, &around), a) << *it;
          ASSERT_EQ(grid.KthNearestDistance2(q, k, 2, &kth_with_ids, &around, ids.data()), a) << *it;
          if (!a) continue;
          ++certain;
          ASSERT_EQ(with, BruteNearest(points, q, k)) << *it << " k " << k;
          ASSERT_EQ(without, with) << *it << " k " << k;
          ASSERT_EQ(kth, with.back().first) << *it << " k " << k;
          ASSERT_EQ(kth_with_ids, kth) << *it << " k " << k;
          for (std::size_t t = 0; t < k; ++t) {
            ASSERT_EQ(ids[t], with[t].second) << *it << " k " << k << " #" << t;
          }
        }
      }
    }
    EXPECT_EQ(queried, 3 * ((points.size() + 2) / 3));  // every point is in one cell
    if (cell >= 0.3) {
      EXPECT_GT(certain, 9 * queried / 10);
    }
  }
}

// Radius queries, with radii from a fraction of a cell to beyond the block
// (then the cells outside it are looked up), find exactly the points within r.
TEST(PointGrid, WithinRadiusAgreesWithBruteForceWithAndWithoutTheBlock) {
  const std::vector<Point> points = MixedCloud();
  const double cell = 0.06;
  const PointGrid grid(points, cell);
  std::vector<Neighbor> with, without;
  std::size_t found = 0;
  PointGrid::Block around;
  for (std::size_t c = 0; c < grid.CellCount(); c += 3) {
    grid.Around(c, &around);
    const std::uint32_t i = *grid.Points(c).first;
    const Point& q = points[i];
    for (double r : {0.3 * cell, cell, 2.5 * cell}) {
      with.clear();
      without.clear();
      grid.WithinRadius(q, r, &with, &around);
      grid.WithinRadius(q, r, &without);
      std::sort(with.begin(), with.end());
      std::sort(without.begin(), without.end());
      std::vector<Neighbor> brute;
      for (std::uint32_t j = 0; j < points.size(); ++j) {
        const double d2 = Distance2(points[j], q);
        if (d2 <= r * r) brute.push_back({d2, j});
      }
      std::sort(brute.begin(), brute.end());
      ASSERT_EQ(with, brute) << i << " r " << r;
      ASSERT_EQ(without, brute) << i << " r " << r;
      found += brute.size();
    }
  }
  EXPECT_GT(found, grid.CellCount());
}

}  // namespace
}  // namespace ogskel
