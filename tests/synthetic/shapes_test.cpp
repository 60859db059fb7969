#include "ogskel/synthetic/shapes.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ogskel::synthetic {
namespace {

using Vec3 = std::array<double, 3>;

// How far beyond the tube radius points may lie from the truth: the genus-2
// and pretzel truths are theta graphs whose bridges lie up to r/4 from the
// centre circles the tori were made of; the plate's truth is the lattice
// between its holes (a point beside a hole lies up to 1.52 r from it).
double Slack(Shape shape) {
  switch (shape) {
    case Shape::kGenus2:
    case Shape::kPretzel: return 0.26;
    case Shape::kPlate: return 0.53;
    default: return 1e-5;
  }
}

Vec3 Point(const Scan& s, std::size_t i) {
  return {s.xyz[3 * i], s.xyz[3 * i + 1], s.xyz[3 * i + 2]};
}
std::size_t Count(const Scan& s) { return s.xyz.size() / 3; }

// Distance from p to the truth polylines, and the closest truth point.
double TruthDistance(const GroundTruth& t, const Vec3& p, Vec3* closest = nullptr) {
  double best = 1e300;
  for (const auto& curve : t.curves) {
    for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
      const Vec3& a = curve[i];
      const Vec3& b = curve[i + 1];
      Vec3 d{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      double u = len2 > 0 ? ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1] + (p[2] - a[2]) * d[2]) / len2
                          : 0;
      u = std::clamp(u, 0.0, 1.0);
      const Vec3 c{a[0] + u * d[0], a[1] + u * d[1], a[2] + u * d[2]};
      const double dist = std::hypot(p[0] - c[0], p[1] - c[1], p[2] - c[2]);
      if (dist < best) {
        best = dist;
        if (closest) *closest = c;
      }
    }
  }
  return best;
}

class AllShapes : public ::testing::TestWithParam<Shape> {};
INSTANTIATE_TEST_SUITE_P(Shapes, AllShapes, ::testing::ValuesIn(kAllShapes),
                         [](const auto& param_info) { return std::string(ShapeName(param_info.param)); });

TEST(ParseShape, RoundTripsNamesAndRejectsUnknown) {
  for (Shape s : kAllShapes) {
    auto parsed = ParseShape(ShapeName(s));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, s);
  }
  auto bad = ParseShape("torus");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), ::testing::HasSubstr("torus"));
}

TEST_P(AllShapes, DeterministicPerSeed) {
  ScanOptions o;
  o.points = 3000;
  o.noise = 0.02;
  o.holes = 2;
  o.outliers = 0.05;
  o.random_rotation = true;
  o.seed = 42;
  const Scan a = GenerateScan(GetParam(), o);
  const Scan b = GenerateScan(GetParam(), o);
  EXPECT_EQ(a.xyz, b.xyz);
  ASSERT_EQ(a.truth.curves.size(), b.truth.curves.size());
  EXPECT_EQ(a.truth.curves, b.truth.curves);
  o.seed = 43;
  const Scan c = GenerateScan(GetParam(), o);
  EXPECT_NE(a.xyz, c.xyz);
}

TEST_P(AllShapes, ExactlyTheRequestedCount) {
  for (std::uint64_t n : {0ull, 1ull, 777ull, 5000ull}) {
    ScanOptions o;
    o.points = n;
    EXPECT_EQ(Count(GenerateScan(GetParam(), o)), n);
    o.one_sided = true;
    o.density_gradient = 2;
    o.noise = 0.05;
    EXPECT_EQ(Count(GenerateScan(GetParam(), o)), n);
  }
}

TEST_P(AllShapes, PointsLieOnTheTubeAroundTheTruth) {
  ScanOptions o;
  o.points = 4000;
  o.radius = 0.5;
  const Scan s = GenerateScan(GetParam(), o);
  const double slack = Slack(GetParam());
  double min_d = 1e300, max_d = 0;
  for (std::size_t i = 0; i < Count(s); ++i) {
    const double d = TruthDistance(s.truth, Point(s, i));
    min_d = std::min(min_d, d);
    max_d = std::max(max_d, d);
  }
  EXPECT_LE(max_d, o.radius * (1 + slack));
  const Shape sh = GetParam();
  if (sh == Shape::kTube || sh == Shape::kRing || sh == Shape::kY || sh == Shape::kWindows ||
      sh == Shape::kEightBridge) {
    EXPECT_GE(min_d, o.radius * (1 - 1e-5));  // constant radius: exactly on the surface
  } else if (sh == Shape::kTree || sh == Shape::kTree3) {
    EXPECT_GE(min_d, o.radius * 0.3);  // twigs are thinner
  }
}

TEST_P(AllShapes, NoiseStaysWithinABoundOfTheSurface) {
  ScanOptions o;
  o.points = 4000;
  o.noise = 0.05;
  const Scan s = GenerateScan(GetParam(), o);
  const double slack = Slack(GetParam());
  double sum_sq = 0;
  for (std::size_t i = 0; i < Count(s); ++i) {
    const double d = TruthDistance(s.truth, Point(s, i));
    EXPECT_LE(d, o.radius * (1 + slack + 6 * o.noise));
    sum_sq += (d - 1) * (d - 1);
  }
  if (GetParam() == Shape::kTube || GetParam() == Shape::kRing) {
    const double rms = std::sqrt(sum_sq / Count(s));  // radial component of the noise
    EXPECT_NEAR(rms, o.noise, 0.01);
  }
}

TEST_P(AllShapes, TruthCountsAreConsistent) {
  const Scan s = GenerateScan(GetParam(), ScanOptions{});
  switch (GetParam()) {
    case Shape::kTube: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                                 std::make_tuple(0, 2, 0)); break;
    case Shape::kRing: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                                 std::make_tuple(1, 0, 0)); break;
    case Shape::kY: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                              std::make_tuple(0, 3, 1)); break;
    case Shape::kGenus2: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                                   std::make_tuple(2, 0, 2)); break;
    case Shape::kTree:
      EXPECT_EQ(s.truth.cycles, 0);
      EXPECT_GE(s.truth.endpoints, 5);  // >= 4 tips + the trunk base
      EXPECT_GE(s.truth.junctions, 2);
      EXPECT_EQ(s.truth.endpoints, s.truth.junctions + 2);  // a tree of degree-3 junctions
      break;
    case Shape::kWindows: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                                    std::make_tuple(4, 0, 5)); break;
    case Shape::kEightBridge:
      EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions), std::make_tuple(2, 0, 2));
      break;
    case Shape::kPretzel: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                                    std::make_tuple(3, 0, 4)); break;
    case Shape::kTree3: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                                  std::make_tuple(0, 9, 7)); break;
    case Shape::kPlate: EXPECT_EQ(std::tie(s.truth.cycles, s.truth.endpoints, s.truth.junctions),
                                  std::make_tuple(9, 0, 12)); break;
  }
  for (const auto& c : s.truth.curves) EXPECT_GE(c.size(), 2u);
}

// The truth curves, as a graph whose nodes are their (shared) end points, have
// the cycles, endpoints and junctions the truth states.
TEST_P(AllShapes, TruthGraphHasTheStatedTopology) {
  ScanOptions o;
  o.points = 10;
  const GroundTruth t = GenerateScan(GetParam(), o).truth;
  std::vector<Vec3> nodes;
  auto node_of = [&](const Vec3& p) {
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (std::hypot(p[0] - nodes[i][0], p[1] - nodes[i][1], p[2] - nodes[i][2]) < 1e-6) return i;
    }
    nodes.push_back(p);
    return nodes.size() - 1;
  };
  std::vector<std::array<std::size_t, 2>> edges;
  for (const auto& c : t.curves) edges.push_back({node_of(c.front()), node_of(c.back())});
  std::vector<int> degree(nodes.size(), 0);
  std::vector<std::size_t> parent(nodes.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::size_t components = nodes.size();
  for (const auto& e : edges) {
    ++degree[e[0]];
    ++degree[e[1]];
    const std::size_t a = find(e[0]), b = find(e[1]);
    if (a != b) {
      parent[a] = b;
      --components;
    }
  }
  EXPECT_EQ(components, 1u);
  EXPECT_EQ(int(edges.size() - nodes.size() + components), t.cycles);
  EXPECT_EQ(int(std::count(degree.begin(), degree.end(), 1)), t.endpoints);
  EXPECT_EQ(int(std::count_if(degree.begin(), degree.end(), [](int d) { return d >= 3; })), t.junctions);
}

TEST(Plate, PointsLieOnThePlateOutsideItsHoles) {
  ScanOptions o;
  o.points = 6000;
  const Scan s = GenerateScan(Shape::kPlate, o);
  ASSERT_EQ(Count(s), 6000u);
  int faces = 0, sides = 0, walls = 0;
  for (std::size_t i = 0; i < Count(s); ++i) {
    const Vec3 p = Point(s, i);
    ASSERT_LE(std::abs(p[0]), 7.5 + 1e-5);
    ASSERT_LE(std::abs(p[1]), 7.5 + 1e-5);
    ASSERT_LE(std::abs(p[2]), 0.5 + 1e-5);
    double hole = 1e300;  // distance from the nearest hole axis
    for (int a = -1; a <= 1; ++a) {
      for (int b = -1; b <= 1; ++b) hole = std::min(hole, std::hypot(p[0] - 5 * a, p[1] - 5 * b));
    }
    ASSERT_GE(hole, 1.5 - 1e-5) << "point " << i << " inside a hole";
    if (std::abs(std::abs(p[2]) - 0.5) < 1e-5) {
      ++faces;
    } else if (std::abs(std::abs(p[0]) - 7.5) < 1e-5 || std::abs(std::abs(p[1]) - 7.5) < 1e-5) {
      ++sides;
    } else {
      EXPECT_NEAR(hole, 1.5, 1e-5);
      ++walls;
    }
  }
  // Area-uniform: faces 322.8, sides 60, hole walls 84.8 of 467.6.
  EXPECT_NEAR(faces / 6000.0, 322.8 / 467.6, 0.03);
  EXPECT_NEAR(sides / 6000.0, 60.0 / 467.6, 0.02);
  EXPECT_NEAR(walls / 6000.0, 84.8 / 467.6, 0.02);
}

// The outward normal of a constant-radius tube at p points from the closest truth point.
TEST(OneSided, KeepsTheSideFacingTheScanner) {
  for (Shape shape : {Shape::kTube, Shape::kRing, Shape::kY}) {
    for (bool rotate : {false, true}) {
      ScanOptions o;
      o.points = 3000;
      o.one_sided = true;
      o.view_direction = {0.3, -0.5, 0.8};
      o.random_rotation = rotate;
      o.seed = 5;
      const Scan s = GenerateScan(shape, o);
      ASSERT_EQ(Count(s), o.points);
      const double vn = std::hypot(0.3, 0.5, 0.8);
      double mean_dot = 0;
      for (std::size_t i = 0; i < Count(s); ++i) {
        Vec3 c{0, 0, 0};
        const Vec3 p = Point(s, i);
        const double d = TruthDistance(s.truth, p, &c);
        const double dot = ((p[0] - c[0]) * 0.3 - (p[1] - c[1]) * 0.5 + (p[2] - c[2]) * 0.8) / (d * vn);
        EXPECT_GT(dot, -1e-4) << ShapeName(shape) << " point " << i;
        mean_dot += dot / Count(s);
      }
      EXPECT_GT(mean_dot, 0.1) << ShapeName(shape);  // facing, not grazing
    }
  }
}

TEST(Outliers, AddTheRequestedFractionInsideTheBoundingBox) {
  ScanOptions o;
  o.points = 4000;
  const Scan clean = GenerateScan(Shape::kRing, o);
  o.outliers = 0.1;
  const Scan noisy = GenerateScan(Shape::kRing, o);
  ASSERT_EQ(Count(noisy), 4400u);
  // The surface part is unchanged; the extra points are in the bounding box.
  EXPECT_TRUE(std::equal(clean.xyz.begin(), clean.xyz.end(), noisy.xyz.begin()));
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < Count(clean); ++i)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], Point(clean, i)[a]);
      hi[a] = std::max(hi[a], Point(clean, i)[a]);
    }
  int far = 0;
  for (std::size_t i = Count(clean); i < Count(noisy); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(Point(noisy, i)[a], lo[a] - 1e-5);
      EXPECT_LE(Point(noisy, i)[a], hi[a] + 1e-5);
    }
    far += TruthDistance(noisy.truth, Point(noisy, i)) > 1.5;
  }
  EXPECT_GT(far, 100);  // many of them are off the surface
}

TEST(Holes, RemoveASubsetOfThePoints) {
  ScanOptions o;
  o.points = 6000;
  o.seed = 9;
  const Scan full = GenerateScan(Shape::kTube, o);
  o.holes = 4;
  o.hole_radius = 1.5;
  const Scan holed = GenerateScan(Shape::kTube, o);
  const std::size_t n = Count(holed);
  // Tube area 2 pi 16 + 4 pi ~ 113; each hole removes at most pi 1.5^2 ~ 7.
  EXPECT_LT(n, 6000u);
  EXPECT_GT(n, 6000u * (1 - 4 * 7.1 / 113) - 60);
  std::set<std::array<float, 3>> all;
  for (std::size_t i = 0; i < Count(full); ++i)
    all.insert({full.xyz[3 * i], full.xyz[3 * i + 1], full.xyz[3 * i + 2]});
  for (std::size_t i = 0; i < n; ++i)
    EXPECT_TRUE(all.count({holed.xyz[3 * i], holed.xyz[3 * i + 1], holed.xyz[3 * i + 2]}));
  o.holes = 8;
  EXPECT_LT(Count(GenerateScan(Shape::kTube, o)), n);
}

TEST(DensityGradient, VariesDensityAlongTheMainAxis) {
  ScanOptions o;
  o.points = 20000;
  o.density_gradient = 3;
  const Scan s = GenerateScan(Shape::kTube, o);
  // Tube axis x in [-8, 8], caps to +-9: density 1 + 3 t with t = (x + 9) / 18.
  int low = 0, high = 0;
  for (std::size_t i = 0; i < Count(s); ++i) {
    const double x = Point(s, i)[0];
    low += x > -8 && x < -4;
    high += x > 4 && x < 8;
  }
  EXPECT_NEAR(double(low) / high, 1.5 / 3.5, 0.06);
}

TEST_P(AllShapes, RotationPreservesDistancesToTheTruth) {
  ScanOptions o;
  o.points = 2000;
  o.noise = 0.03;
  o.seed = 11;
  const Scan plain = GenerateScan(GetParam(), o);
  o.random_rotation = true;
  const Scan rotated = GenerateScan(GetParam(), o);
  ASSERT_EQ(Count(plain), Count(rotated));
  EXPECT_NE(plain.xyz, rotated.xyz);
  for (std::size_t i = 0; i < Count(plain); i += 7) {
    EXPECT_NEAR(TruthDistance(plain.truth, Point(plain, i)),
                TruthDistance(rotated.truth, Point(rotated, i)), 1e-4);
    const std::size_t j = (i * 31 + 5) % Count(plain);
    const Vec3 a = Point(plain, i), b = Point(plain, j), c = Point(rotated, i), d = Point(rotated, j);
    EXPECT_NEAR(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]),
                std::hypot(c[0] - d[0], c[1] - d[1], c[2] - d[2]), 1e-4);
  }
}

TEST(RandomRotation, DiffersBetweenSeeds) {
  ScanOptions o;
  o.points = 10;
  o.random_rotation = true;
  o.seed = 1;
  const Scan a = GenerateScan(Shape::kTube, o);
  o.seed = 2;
  const Scan b = GenerateScan(Shape::kTube, o);
  EXPECT_NE(a.truth.curves[0][1], b.truth.curves[0][1]);
  // The end of the tube axis stays 8 radii from its start.
  const auto& c = a.truth.curves[0];
  EXPECT_NEAR(std::hypot(c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]), 16, 1e-9);
}

}  // namespace
}  // namespace ogskel::synthetic
