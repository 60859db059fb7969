// End-to-end tests of skeletonize() on synthetic scans with known skeletons:
// topology (components, cycles, endpoints, junctions), centredness and
// coverage against the ground-truth curves, under the imperfections of real
// scans. Fixed seeds; the thresholds are properties of a correct skeleton, not
// recorded outputs.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/synthetic/shapes.h"

namespace ogskel {
namespace {

using synthetic::Shape;

struct Condition {
  const char* name;
  void (*apply)(synthetic::ScanOptions&);
};

const Condition kConditions[] = {
    {"clean", [](synthetic::ScanOptions&) {}},
    {"noise", [](synthetic::ScanOptions& o) { o.noise = 0.05; }},
    {"outliers", [](synthetic::ScanOptions& o) { o.outliers = 0.02; }},
    {"holes", [](synthetic::ScanOptions& o) { o.holes = 5; }},
    {"one_sided", [](synthetic::ScanOptions& o) { o.one_sided = true; }},
    {"density", [](synthetic::ScanOptions& o) { o.density_gradient = 4; }},
    {"rotated", [](synthetic::ScanOptions& o) { o.random_rotation = true; }},
};

// Distance from p to the polyline set.
double DistanceToCurves(const std::array<double, 3>& p, const synthetic::GroundTruth& truth) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& curve : truth.curves) {
    for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
      const auto& a = curve[i];
      const auto& b = curve[i + 1];
      double ab[3], ap[3], len2 = 0, t = 0;
      for (int k = 0; k < 3; ++k) {
        ab[k] = b[k] - a[k];
        ap[k] = p[k] - a[k];
        len2 += ab[k] * ab[k];
        t += ab[k] * ap[k];
      }
      t = len2 > 0 ? std::clamp(t / len2, 0.0, 1.0) : 0.0;
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (ap[k] - t * ab[k]) * (ap[k] - t * ab[k]);
      best = std::min(best, std::sqrt(d2));
    }
  }
  return best;
}

struct ScanRun {
  synthetic::Scan scan;
  Skeleton skeleton;
  SkeletonTopology topology;
};

ScanRun Skeletonize(Shape shape, const Condition& condition, std::uint64_t seed,
                std::uint64_t points = 100000) {
  synthetic::ScanOptions o;
  o.points = points;
  o.seed = seed;
  condition.apply(o);
  ScanRun run;
  run.scan = synthetic::GenerateScan(shape, o);
  auto sk = skeletonize({run.scan.xyz.data(), run.scan.xyz.size() / 3});
  EXPECT_TRUE(sk.ok()) << sk.status();
  if (sk.ok()) run.skeleton = *std::move(sk);
  run.topology = ComputeTopology(run.skeleton);
  return run;
}

std::string Describe(const ScanRun& run) {
  const SkeletonTopology& t = run.topology;
  return "got components=" + std::to_string(t.components) + " cycles=" + std::to_string(t.cycles) +
         " endpoints=" + std::to_string(t.endpoints) + " junctions=" + std::to_string(t.junctions) +
         " nodes=" + std::to_string(run.skeleton.nodes.size());
}

constexpr double kNoMeanLimit = std::numeric_limits<double>::infinity();

// The skeleton lies inside the tubes (radius 1, twigs thinner): every node is
// within two radii of the true curve and on average much closer (mean_limit);
// and every part of the true skeleton has a node near it.
void ExpectCentredAndCovering(const ScanRun& run, double mean_limit, double coverage_radius) {
  ASSERT_FALSE(run.skeleton.nodes.empty());
  double sum = 0, worst = 0;
  for (const SkeletonNode& n : run.skeleton.nodes) {
    const double d = DistanceToCurves(n.position, run.scan.truth);
    sum += d;
    worst = std::max(worst, d);
  }
  EXPECT_LT(sum / double(run.skeleton.nodes.size()), mean_limit);
  EXPECT_LT(worst, 2.0);
  // Coverage: every sample of the true curves (every 0.5 units) lies near an
  // edge of the skeleton.
  synthetic::GroundTruth skeleton_as_curves;
  for (const auto& e : run.skeleton.edges) {
    skeleton_as_curves.curves.push_back(
        {run.skeleton.nodes[e[0]].position, run.skeleton.nodes[e[1]].position});
  }
  for (const auto& n : run.skeleton.nodes) skeleton_as_curves.curves.push_back({n.position, n.position});
  for (const auto& curve : run.scan.truth.curves) {
    for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
      double len = 0;
      for (int k = 0; k < 3; ++k) len += (curve[i + 1][k] - curve[i][k]) * (curve[i + 1][k] - curve[i][k]);
      len = std::sqrt(len);
      const int steps = std::max(1, int(len / 0.5));
      for (int s = 0; s <= steps; ++s) {
        std::array<double, 3> p;
        for (int k = 0; k < 3; ++k) p[k] = curve[i][k] + (curve[i + 1][k] - curve[i][k]) * s / steps;
        EXPECT_LT(DistanceToCurves(p, skeleton_as_curves), coverage_radius)
            << "no skeleton near (" << p[0] << ", " << p[1] << ", " << p[2] << ")";
      }
    }
  }
}

class TopologyTest : public ::testing::TestWithParam<std::tuple<int, std::uint64_t>> {
 protected:
  const Condition& condition() const { return kConditions[std::get<0>(GetParam())]; }
  std::uint64_t seed() const { return std::get<1>(GetParam()); }
  // One-sided scans: the centredness of the nodes is checked on its own, in
  // OneSided.* below, so that a miss there does not hide the topology here.
  double MeanLimit(double limit) const {
    return std::string(condition().name) == "one_sided" ? kNoMeanLimit : limit;
  }
};

TEST_P(TopologyTest, TubeIsOnePathWithTwoEnds) {
  const ScanRun run = Skeletonize(Shape::kTube, condition(), seed());
  EXPECT_EQ(run.topology.components, 1u) << Describe(run);
  EXPECT_EQ(run.topology.cycles, 0u) << Describe(run);
  EXPECT_EQ(run.topology.endpoints, 2u) << Describe(run);
  EXPECT_EQ(run.topology.junctions, 0u) << Describe(run);
  ExpectCentredAndCovering(run, MeanLimit(0.3), 2.0);
}

TEST_P(TopologyTest, RingIsOneCycle) {
  const ScanRun run = Skeletonize(Shape::kRing, condition(), seed());
  EXPECT_EQ(run.topology.components, 1u) << Describe(run);
  EXPECT_EQ(run.topology.cycles, 1u) << Describe(run);
  EXPECT_EQ(run.topology.endpoints, 0u) << Describe(run);
  ExpectCentredAndCovering(run, MeanLimit(0.3), 2.0);
}

TEST_P(TopologyTest, YHasThreeEndsAndOneJunction) {
  const ScanRun run = Skeletonize(Shape::kY, condition(), seed());
  EXPECT_EQ(run.topology.components, 1u) << Describe(run);
  EXPECT_EQ(run.topology.cycles, 0u) << Describe(run);
  EXPECT_EQ(run.topology.endpoints, 3u) << Describe(run);
  EXPECT_EQ(run.topology.junctions, 1u) << Describe(run);
  ExpectCentredAndCovering(run, MeanLimit(0.35), 2.0);
}

TEST_P(TopologyTest, Genus2HasTwoCycles) {
  const ScanRun run = Skeletonize(Shape::kGenus2, condition(), seed());
  EXPECT_EQ(run.topology.components, 1u) << Describe(run);
  EXPECT_EQ(run.topology.cycles, 2u) << Describe(run);
  EXPECT_EQ(run.topology.endpoints, 0u) << Describe(run);
  ExpectCentredAndCovering(run, MeanLimit(0.35), 2.0);
}

TEST_P(TopologyTest, TreeEndsAtItsTips) {
  const ScanRun run = Skeletonize(Shape::kTree, condition(), seed());
  EXPECT_EQ(run.topology.components, 1u) << Describe(run);
  EXPECT_EQ(run.topology.cycles, 0u) << Describe(run);
  EXPECT_EQ(int(run.topology.endpoints), run.scan.truth.endpoints) << Describe(run);
  // Two branch points close together may come out as one node of degree 4.
  EXPECT_LE(int(run.topology.junctions), run.scan.truth.junctions) << Describe(run);
  EXPECT_GE(int(run.topology.junctions), run.scan.truth.junctions - 1) << Describe(run);
  ExpectCentredAndCovering(run, MeanLimit(0.35), 2.0);
}

INSTANTIATE_TEST_SUITE_P(
    Scans, TopologyTest,
    ::testing::Combine(::testing::Range(0, int(std::size(kConditions))), ::testing::Values(1, 2)),
    [](const ::testing::TestParamInfo<TopologyTest::ParamType>& param_info) {
      return std::string(kConditions[std::get<0>(param_info.param)].name) + "_seed" +
             std::to_string(std::get<1>(param_info.param));
    });

// One-sided scans (issue 8: "one-sided scans ... hold"): the centroid of a
// half cross-section lies about 0.64 r off the axis; the skeleton should not.
TEST(OneSided, TubeStaysOnTheAxis) {
  synthetic::ScanOptions o;
  o.points = 100000;
  o.one_sided = true;
  const synthetic::Scan scan = synthetic::GenerateScan(Shape::kTube, o);
  auto a = skeletonize({scan.xyz.data(), scan.xyz.size() / 3});
  ASSERT_TRUE(a.ok());
  // Median over nodes: the two end nodes stand for partial cross-sections.
  std::vector<double> d;
  for (const auto& n : a->nodes) d.push_back(DistanceToCurves(n.position, scan.truth));
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  EXPECT_LT(d[d.size() / 2], 0.15) << "median distance of the nodes from the axis (radius 1)";
  // The radius estimate follows the tube radius (1) within 20%, over the
  // nodes that absorbed points.
  double radius = 0;
  int weighted = 0;
  for (const auto& n : a->nodes) {
    if (n.weight == 0) continue;
    radius += n.radius;
    ++weighted;
  }
  ASSERT_GT(weighted, 0);
  EXPECT_NEAR(radius / weighted, 1.0, 0.2);
}

// The centredness the scan conditions above ask of the other conditions, on
// one-sided scans of every shape (mean distance of the nodes from the true
// curve, tube radius 1).
TEST(OneSided, EveryShapeIsCentred) {
  for (Shape shape : {Shape::kTube, Shape::kRing, Shape::kY, Shape::kGenus2, Shape::kTree}) {
    SCOPED_TRACE(std::string(synthetic::ShapeName(shape)));
    const ScanRun run = Skeletonize(shape, kConditions[4], 1);
    ASSERT_STREQ(kConditions[4].name, "one_sided");
    ASSERT_FALSE(run.skeleton.nodes.empty());
    double sum = 0;
    for (const SkeletonNode& n : run.skeleton.nodes) sum += DistanceToCurves(n.position, run.scan.truth);
    const double limit = shape == Shape::kTube || shape == Shape::kRing ? 0.3 : 0.35;
    EXPECT_LT(sum / double(run.skeleton.nodes.size()), limit) << Describe(run);
  }
}

// The paper's plain output is always available: E/V reduction, centroids.
TEST(RawMode, TubeGivesAConnectedAcyclicOrShortSkeleton) {
  synthetic::ScanOptions o;
  o.points = 20000;
  const synthetic::Scan scan = synthetic::GenerateScan(Shape::kTube, o);
  SkeletonizeOptions raw;
  raw.raw = true;
  auto sk = skeletonize({scan.xyz.data(), scan.xyz.size() / 3}, raw);
  ASSERT_TRUE(sk.ok());
  EXPECT_GT(sk->stats.e_merges + sk->stats.v_merges, 0u);
  EXPECT_LT(sk->nodes.size(), sk->stats.leaves);  // the reduction merged cells
  EXPECT_EQ(ComputeTopology(*sk).components, 1u);
}

}  // namespace
}  // namespace ogskel
