// The generalized winding number's clustered sum (core/src/winding.h, a
// private helper: this test includes it directly) against the direct sum
// over every sample, on a sampled sphere.
#include "winding.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"
#include "stage_util.h"

namespace ogskel {
namespace {

using testing_util::Prepare;
using testing_util::Stages;

// A sphere of radius `radius` around `centre`, n points on a Fibonacci spiral
// (about evenly spaced).
testing_util::Cloud Sphere(const Vec3& centre, double radius, int n) {
  testing_util::Cloud c;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n;
    const double r = std::sqrt(1 - z * z);
    const double t = golden * i;
    c.push_back(centre[0] + radius * r * std::cos(t));
    c.push_back(centre[1] + radius * r * std::sin(t));
    c.push_back(centre[2] + radius * z);
  }
  return c;
}

// Exact inward normals of the sphere.
std::vector<Vec3> Inward(const WorkingPoints& points, const Vec3& centre) {
  std::vector<Vec3> out;
  for (const Vec3& p : points.position) {
    const Vec3 d = geometry::Sub(centre, p);
    out.push_back(geometry::Scale(d, 1 / geometry::Norm(d)));
  }
  return out;
}

// The same disc model as WindingNumber, summed over every sample.
double DirectSum(const WorkingPoints& points, const NeighborGraph& g, const std::vector<Vec3>& inward,
                 const Vec3& q) {
  const double floor = 0.5 * g.median_spacing;
  double w = 0;
  for (std::uint32_t s = 0; s < points.size(); ++s) {
    if (g.stray[s]) continue;
    const double area = std::numbers::pi / 8 * g.spacing[s] * g.spacing[s];
    const Vec3 e = geometry::Sub(points.position[s], q);
    const double r = std::max(geometry::Norm(e), floor);
    w -= area * geometry::Dot(e, inward[s]) / (4 * std::numbers::pi * r * r * r);
  }
  return w;
}

// Queries from the centre to far outside, along a direction that is no
// sample's, at depths where the clusters near the query are of every size.
// The sphere is placed so that the cubes of every level straddle zero on each
// axis (their indices are negative on one side).
TEST(WindingNumber, ClusteredSumFollowsTheDirectSum) {
  const Vec3 centre{-0.37, 0.21, -0.05};
  const Stages s = Prepare(Sphere(centre, 10, 20000));
  ASSERT_GT(s.points.size(), 10000u);
  const std::vector<Vec3> inward = Inward(s.points, centre);
  const WindingNumber winding(s.points, s.graph, inward);
  const Vec3 dir = [] {
    const Vec3 d{0.48, -0.6, 0.64};
    return geometry::Scale(d, 1 / geometry::Norm(d));
  }();
  for (double depth : {0.0, 3.0, 6.0, 8.5, 9.5, 10.5, 12.0, 15.0, 25.0, 60.0}) {
    const Vec3 q = geometry::Add(centre, geometry::Scale(dir, depth));
    const double direct = DirectSum(s.points, s.graph, inward, q);
    EXPECT_NEAR(winding.At(q), direct, 0.02) << "at distance " << depth << " from the centre";
    // The model itself: near 1 inside, near 0 outside (a sample's disc, from
    // its 8th neighbour's distance, only approximates its share of the area).
    if (depth < 9) {
      EXPECT_GT(direct, 0.6) << depth;
    } else if (depth > 11) {
      EXPECT_LT(direct, 0.1) << depth;
    }
  }
}

}  // namespace
}  // namespace ogskel
