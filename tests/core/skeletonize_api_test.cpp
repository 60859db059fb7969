// The skeletonize() entry point: argument checks, degenerate input, stats,
// labels, modes, cancellation, progress and determinism.
#include "ogskel/core/skeletonize.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <future>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/synthetic/shapes.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

using ::testing::HasSubstr;
using testing_util::Cloud;
using testing_util::View;

Cloud TubeScan(std::uint64_t points = 20000, std::uint64_t seed = 3,
               synthetic::Shape shape = synthetic::Shape::kTube) {
  synthetic::ScanOptions so;
  so.points = points;
  so.seed = seed;
  return synthetic::GenerateScan(shape, so).xyz;
}

// Checks every node index of the skeleton is in range and edges are a < b,
// sorted and unique.
void ExpectWellFormed(const Skeleton& s) {
  for (std::size_t i = 0; i < s.edges.size(); ++i) {
    EXPECT_LT(s.edges[i][0], s.edges[i][1]);
    EXPECT_LT(s.edges[i][1], s.nodes.size());
    if (i > 0) {
      EXPECT_LT(s.edges[i - 1], s.edges[i]);
    }
  }
  for (const SkeletonNode& n : s.nodes) {
    for (double v : n.position) EXPECT_TRUE(std::isfinite(v));
    EXPECT_GT(n.weight, 0);
    EXPECT_GE(n.radius, 0);
    EXPECT_TRUE(std::isfinite(n.radius));
  }
}

// ---- Invalid arguments ------------------------------------------------------

TEST(SkeletonizeApi, EmptyCloudIsInvalid) {
  auto r = skeletonize({nullptr, 0});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("empty"));
  const float p[3] = {0, 0, 0};
  EXPECT_EQ(skeletonize({p, 0}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SkeletonizeApi, NullPointerIsInvalid) {
  auto r = skeletonize({nullptr, 10});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("null"));
}

TEST(SkeletonizeApi, NonFiniteNamesFirstBadIndex) {
  Cloud cloud = TubeScan(2000);
  Cloud nan = cloud;
  nan[3 * 1234 + 2] = std::numeric_limits<float>::quiet_NaN();
  nan[3 * 1500] = std::numeric_limits<float>::infinity();
  auto r = skeletonize(View(nan));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("point 1234"));
  EXPECT_THAT(r.status().message(), HasSubstr("NaN"));
  Cloud inf = cloud;
  inf[3 * 7 + 1] = -std::numeric_limits<float>::infinity();
  auto r2 = skeletonize(View(inf));
  EXPECT_EQ(r2.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r2.status().message(), HasSubstr("point 7"));
  EXPECT_THAT(r2.status().message(), HasSubstr("Inf"));
}

struct BadOption {
  std::string name;
  SkeletonizeOptions options;
};

std::vector<BadOption> BadOptions() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<BadOption> bad;
  auto add = [&](const std::string& name, auto set) {
    SkeletonizeOptions o;
    set(o);
    bad.push_back({name, o});
  };
  add("max_points_per_leaf", [](SkeletonizeOptions& o) { o.max_points_per_leaf = (1u << 31) + 1; });
  add("max_points_per_leaf", [](SkeletonizeOptions& o) { o.max_points_per_leaf = 0xffffffffu; });
  add("max_depth", [](SkeletonizeOptions& o) { o.max_depth = 0; });
  add("max_depth", [](SkeletonizeOptions& o) { o.max_depth = 21; });
  add("max_depth", [](SkeletonizeOptions& o) { o.max_depth = -3; });
  add("degenerate_floor", [](SkeletonizeOptions& o) { o.degenerate_floor = -0.01; });
  add("degenerate_floor", [&](SkeletonizeOptions& o) { o.degenerate_floor = nan; });
  add("degenerate_floor", [](SkeletonizeOptions& o) { o.degenerate_floor = 1.5; });
  add("slab_width", [](SkeletonizeOptions& o) { o.slab_width = 0.2; });
  add("slab_width", [](SkeletonizeOptions& o) { o.slab_width = 101; });
  add("slab_width", [&](SkeletonizeOptions& o) { o.slab_width = nan; });
  add("slab_width", [](SkeletonizeOptions& o) { o.slab_width = -5; });
  add("spur_length", [](SkeletonizeOptions& o) { o.spur_length = -1; });
  add("spur_length", [&](SkeletonizeOptions& o) { o.spur_length = nan; });
  add("spur_length", [&](SkeletonizeOptions& o) { o.spur_length = inf; });
  add("min_component_fraction", [](SkeletonizeOptions& o) { o.min_component_fraction = -0.1; });
  add("min_component_fraction", [](SkeletonizeOptions& o) { o.min_component_fraction = 1.01; });
  add("min_component_fraction", [&](SkeletonizeOptions& o) { o.min_component_fraction = nan; });
  add("loop_collapse", [](SkeletonizeOptions& o) { o.loop_collapse = -2; });
  add("loop_collapse", [&](SkeletonizeOptions& o) { o.loop_collapse = nan; });
  add("smoothing_iterations", [](SkeletonizeOptions& o) { o.smoothing_iterations = -1; });
  add("smoothing_iterations", [](SkeletonizeOptions& o) { o.smoothing_iterations = 1001; });
  return bad;
}

TEST(SkeletonizeApi, EachOptionOutOfRangeIsNamed) {
  const Cloud cloud = TubeScan(500);
  for (const BadOption& b : BadOptions()) {
    SCOPED_TRACE(b.name);
    const absl::Status s = ValidateOptions(b.options);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(s.message(), HasSubstr(b.name));
    auto r = skeletonize(View(cloud), b.options);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), HasSubstr(b.name));
  }
}

TEST(SkeletonizeApi, NodeSpacingOutOfRangeIsNamed) {
  // node_spacing has no documented range, but a negative or NaN spacing is
  // meaningless and should be named like every other option.
  for (double v : {-1.0, std::numeric_limits<double>::quiet_NaN()}) {
    SkeletonizeOptions o;
    o.node_spacing = v;
    const absl::Status s = ValidateOptions(o);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(s.message(), HasSubstr("node_spacing"));
  }
}

TEST(SkeletonizeApi, BoundaryOptionsAreValid) {
  std::vector<SkeletonizeOptions> good(8);
  good[0].max_points_per_leaf = 1u << 31;
  good[1].max_points_per_leaf = 1;
  good[2].max_depth = 1;
  good[3].max_depth = 20;
  good[4].degenerate_floor = 0;
  good[4].slab_width = 0.25;
  good[5].degenerate_floor = 1;
  good[5].slab_width = 100;
  good[6].min_component_fraction = 1;
  good[6].spur_length = 0;
  good[6].loop_collapse = 0;
  good[7].min_component_fraction = 0;
  good[7].smoothing_iterations = 1000;
  const Cloud cloud = TubeScan(3000);
  for (std::size_t i = 0; i < good.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(ValidateOptions(good[i]).ok()) << ValidateOptions(good[i]);
    auto r = skeletonize(View(cloud), good[i]);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
  }
}

// ---- Degenerate valid input ------------------------------------------------

TEST(SkeletonizeApi, OnePoint) {
  const float p[3] = {1, 2, 3};
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    o.compute_labels = true;
    auto r = skeletonize({p, 1}, o);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->nodes.size(), 1u);
    EXPECT_TRUE(r->edges.empty());
    EXPECT_DOUBLE_EQ(r->nodes[0].position[0], 1);
    EXPECT_DOUBLE_EQ(r->nodes[0].position[1], 2);
    EXPECT_DOUBLE_EQ(r->nodes[0].position[2], 3);
    EXPECT_DOUBLE_EQ(r->nodes[0].weight, 1);
    ASSERT_EQ(r->point_labels.size(), 1u);
    EXPECT_EQ(r->point_labels[0], 0u);
    EXPECT_EQ(r->stats.points, 1u);
    EXPECT_EQ(r->stats.components, 1u);
  }
}

TEST(SkeletonizeApi, TwoPoints) {
  const float p[6] = {0, 0, 0, 1, 0, 0};
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    auto r = skeletonize({p, 2}, o);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    ASSERT_GE(r->nodes.size(), 1u);
    ASSERT_LE(r->nodes.size(), 2u);
    EXPECT_EQ(r->stats.cycles, 0u);
    double weight = 0;
    for (const SkeletonNode& n : r->nodes) weight += n.weight;
    EXPECT_LE(weight, 2);
    for (const SkeletonNode& n : r->nodes) {
      EXPECT_GE(n.position[0], -1e-9);
      EXPECT_LE(n.position[0], 1 + 1e-9);
    }
  }
}

TEST(SkeletonizeApi, AllPointsEqual) {
  Cloud cloud;
  for (int i = 0; i < 5000; ++i) cloud.insert(cloud.end(), {4.f, -1.f, 0.5f});
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    o.compute_labels = true;
    auto r = skeletonize(View(cloud), o);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->nodes.size(), 1u);
    EXPECT_TRUE(r->edges.empty());
    EXPECT_NEAR(r->nodes[0].position[0], 4, 1e-6);
    EXPECT_NEAR(r->nodes[0].position[1], -1, 1e-6);
    EXPECT_NEAR(r->nodes[0].position[2], 0.5, 1e-6);
    EXPECT_DOUBLE_EQ(r->nodes[0].weight, 5000);
    for (std::uint32_t l : r->point_labels) EXPECT_EQ(l, 0u);
    EXPECT_EQ(r->stats.octree_depth, 20u);
  }
}

Cloud LineCloud(std::array<double, 3> origin, std::array<double, 3> dir, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> t(0, 10);
  Cloud cloud;
  for (int i = 0; i < 4000; ++i) {
    const double s = t(rng);
    for (int a = 0; a < 3; ++a) cloud.push_back(float(origin[a] + dir[a] * s));
  }
  return cloud;
}

void ExpectOnLine(const Skeleton& r, std::array<double, 3> origin, std::array<double, 3> dir) {
  const double dd = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
  for (const SkeletonNode& n : r.nodes) {
    double s = 0;
    for (int a = 0; a < 3; ++a) s += (n.position[a] - origin[a]) * dir[a];
    s /= dd;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(n.position[a], origin[a] + s * dir[a], 1e-3);
    EXPECT_GE(s, -1e-3);
    EXPECT_LE(s, 10 + 1e-3);
  }
}

struct Mode {
  const char* name;
  bool raw;
  SkeletonizeOptions::Reduction reduction;
};
constexpr Mode kModes[] = {{"slabs", false, SkeletonizeOptions::Reduction::kGeodesicSlabs},
                           {"ev", false, SkeletonizeOptions::Reduction::kEVPairs},
                           {"raw", true, SkeletonizeOptions::Reduction::kEVPairs}};

TEST(SkeletonizeApi, AxisAlignedCollinearPointsGiveAPath) {
  for (int axis = 0; axis < 3; ++axis) {
    std::array<double, 3> dir{0, 0, 0};
    dir[axis] = 1;
    const std::array<double, 3> origin{1, -2, 0.5};
    const Cloud cloud = LineCloud(origin, dir, 5 + axis);
    for (const Mode& m : kModes) {
      const std::string where = std::string(m.name) + " axis " + std::to_string(axis);
      SCOPED_TRACE(where);
      SkeletonizeOptions o;
      o.raw = m.raw;
      o.reduction = m.reduction;
      auto r = skeletonize(View(cloud), o);
      ASSERT_TRUE(r.ok()) << r.status();
      ExpectWellFormed(*r);
      const SkeletonTopology topo = ComputeTopology(*r);
      // The paper's plain output keeps Eq. 2.2's verdicts: where a line
      // crosses a small leaf's corner next to a larger leaf, the criterion
      // fails and the raw skeleton has several pieces. The default pipeline
      // bridges such gaps.
      if (!m.raw) {
        EXPECT_EQ(topo.components, 1u);
      }
      EXPECT_EQ(topo.cycles, 0u);
      EXPECT_EQ(topo.junctions, 0u);
      EXPECT_GE(r->nodes.size(), 2u);
      ExpectOnLine(*r, origin, dir);
    }
  }
}

TEST(SkeletonizeApi, DiagonalCollinearPointsGiveAPath) {
  // Default options (geodesic slabs with diagonal adjacency). A line along a
  // face diagonal and a generic line in 3-D.
  const std::array<std::array<double, 3>, 2> dirs = {{{1, 1, 0}, {0.3, -0.5, 0.2}}};
  for (const auto& dir : dirs) {
    const std::array<double, 3> origin{1, 2, 0};
    const Cloud cloud = LineCloud(origin, dir, 5);
    const std::string where = "dir " + std::to_string(dir[0]) + " " + std::to_string(dir[1]) + " " +
                              std::to_string(dir[2]);
    SCOPED_TRACE(where);
    auto r = skeletonize(View(cloud));
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    ExpectOnLine(*r, origin, dir);
    const SkeletonTopology topo = ComputeTopology(*r);
    EXPECT_EQ(topo.cycles, 0u);
    EXPECT_EQ(topo.junctions, 0u);
    EXPECT_EQ(topo.components, 1u);
  }
}

TEST(SkeletonizeApi, DiagonalCollinearPointsInEveryModeAreValid) {
  // The E/V modes have face adjacency only, and the paper's octree graph of a
  // diagonal line is no path (a large leaf touches several small ones); the
  // result must still be valid, acyclic and on the line.
  const std::array<double, 3> origin{1, 2, 0}, dir{0.3, -0.5, 0.2};
  const Cloud cloud = LineCloud(origin, dir, 5);
  for (const Mode& m : kModes) {
    SCOPED_TRACE(m.name);
    SkeletonizeOptions o;
    o.raw = m.raw;
    o.reduction = m.reduction;
    auto r = skeletonize(View(cloud), o);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    ExpectOnLine(*r, origin, dir);
    const SkeletonTopology topo = ComputeTopology(*r);
    EXPECT_EQ(topo.cycles, 0u);
    EXPECT_GE(topo.components, 1u);
  }
}

TEST(SkeletonizeApi, CoplanarDiskIsOneComponent) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1, 1);
  Cloud cloud;
  while (cloud.size() < 3 * 6000) {
    const double x = u(rng), y = u(rng);
    if (x * x + y * y > 1) continue;
    cloud.insert(cloud.end(), {float(x), float(y), 3.f});
  }
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    auto r = skeletonize(View(cloud), o);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    EXPECT_EQ(ComputeTopology(*r).components, 1u);
    for (const SkeletonNode& n : r->nodes) {
      EXPECT_NEAR(n.position[2], 3, 1e-4);
      EXPECT_LE(std::hypot(n.position[0], n.position[1]), 1 + 1e-6);
    }
  }
}

// ---- Stats, labels and modes -----------------------------------------------

TEST(SkeletonizeApi, StatsAreFilled) {
  const Cloud cloud = TubeScan(20000);
  auto r = skeletonize(View(cloud));
  ASSERT_TRUE(r.ok()) << r.status();
  const SkeletonStats& s = r->stats;
  EXPECT_EQ(s.points, 20000u);
  EXPECT_EQ(s.max_points_per_leaf, 142u);  // ceil(sqrt(20000))
  EXPECT_GT(s.leaves, 1u);
  EXPECT_EQ(s.graph_vertices, s.leaves);
  EXPECT_GT(s.graph_edges, 0u);
  EXPECT_LE(s.graph_edges, s.candidate_edges);
  EXPECT_GT(s.reduced_vertices, 0u);
  EXPECT_LE(s.reduced_vertices, s.graph_vertices);
  EXPECT_GT(s.octree_depth, 0u);
  EXPECT_LE(s.octree_depth, 20u);
  EXPECT_EQ(s.skeleton_nodes, r->nodes.size());
  EXPECT_EQ(s.skeleton_edges, r->edges.size());
  const SkeletonTopology topo = ComputeTopology(*r);
  EXPECT_EQ(s.components, topo.components);
  EXPECT_EQ(s.cycles, topo.cycles);
  EXPECT_LT(s.stray_points, s.points);
  for (double t : {s.seconds_validate, s.seconds_octree, s.seconds_graph, s.seconds_reduce,
                   s.seconds_refine, s.seconds_total}) {
    EXPECT_GE(t, 0);
    EXPECT_TRUE(std::isfinite(t));
  }
  EXPECT_GE(s.seconds_total, s.seconds_octree);
  ExpectWellFormed(*r);

  SkeletonizeOptions o;
  o.max_points_per_leaf = 37;
  auto r2 = skeletonize(View(cloud), o);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->stats.max_points_per_leaf, 37u);
  EXPECT_GT(r2->stats.leaves, s.leaves);
}

void ExpectLabelsValid(const Skeleton& s, std::size_t n, std::size_t* no_node) {
  ASSERT_EQ(s.point_labels.size(), n);
  *no_node = 0;
  std::vector<double> weight(s.nodes.size(), 0);
  for (std::uint32_t l : s.point_labels) {
    if (l == Skeleton::kNoNode) {
      ++*no_node;
      continue;
    }
    ASSERT_LT(l, s.nodes.size());
    weight[l] += 1;
  }
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    EXPECT_GT(weight[i], 0) << "node " << i << " has no labelled point";
  }
}

TEST(SkeletonizeApi, LabelsOnlyWhenAsked) {
  const Cloud cloud = TubeScan(20000);
  auto without = skeletonize(View(cloud));
  ASSERT_TRUE(without.ok());
  EXPECT_TRUE(without->point_labels.empty());

  SkeletonizeOptions o;
  o.compute_labels = true;
  auto with = skeletonize(View(cloud), o);
  ASSERT_TRUE(with.ok()) << with.status();
  std::size_t no_node = 0;
  ExpectLabelsValid(*with, 20000, &no_node);
  // A clean tube: the only unlabelled points are the stray ones.
  EXPECT_EQ(no_node, with->stats.stray_points);
  // Labels do not change the skeleton.
  ASSERT_EQ(with->nodes.size(), without->nodes.size());
  EXPECT_EQ(with->edges, without->edges);
}

TEST(SkeletonizeApi, LabelsWithOutliersMarkStrayPoints) {
  synthetic::ScanOptions so;
  so.points = 20000;
  so.outliers = 0.01;
  so.seed = 8;
  const Cloud cloud = synthetic::GenerateScan(synthetic::Shape::kRing, so).xyz;
  const std::size_t n = cloud.size() / 3;
  ASSERT_EQ(n, 20200u);
  SkeletonizeOptions o;
  o.compute_labels = true;
  auto r = skeletonize(View(cloud), o);
  ASSERT_TRUE(r.ok()) << r.status();
  std::size_t no_node = 0;
  ExpectLabelsValid(*r, n, &no_node);
  EXPECT_GT(r->stats.stray_points, 0u);
  EXPECT_GE(no_node, r->stats.stray_points);
  // kNoNode only for stray points and dropped components: never most points.
  EXPECT_LT(no_node, n / 10);
  // Surface points (the first 20000) are nearly all labelled.
  std::size_t surface_unlabelled = 0;
  for (std::size_t i = 0; i < 20000; ++i) surface_unlabelled += r->point_labels[i] == Skeleton::kNoNode;
  EXPECT_LT(surface_unlabelled, 200u);
}

TEST(SkeletonizeApi, RawModeLabelsEveryPoint) {
  const Cloud cloud = TubeScan(20000);
  SkeletonizeOptions o;
  o.raw = true;
  o.compute_labels = true;
  auto r = skeletonize(View(cloud), o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectWellFormed(*r);
  std::size_t no_node = 0;
  ExpectLabelsValid(*r, 20000, &no_node);
  EXPECT_EQ(no_node, 0u);
  EXPECT_EQ(r->stats.stray_points, 0u);
  EXPECT_GT(r->stats.e_merges + r->stats.v_merges, 0u);  // raw = E/V reduction
  // Raw nodes are weighted centroids: weight sums to N, and each node sits at
  // the centroid of its labelled points.
  double weight = 0;
  for (const SkeletonNode& n : r->nodes) weight += n.weight;
  EXPECT_DOUBLE_EQ(weight, 20000);
  std::vector<std::array<double, 4>> sum(r->nodes.size(), {0, 0, 0, 0});
  for (std::size_t i = 0; i < 20000; ++i) {
    auto& s = sum[r->point_labels[i]];
    for (int a = 0; a < 3; ++a) s[a] += cloud[3 * i + a];
    s[3] += 1;
  }
  for (std::size_t v = 0; v < r->nodes.size(); ++v) {
    EXPECT_DOUBLE_EQ(sum[v][3], r->nodes[v].weight);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(r->nodes[v].position[a], sum[v][a] / sum[v][3], 1e-4);
  }
}

TEST(SkeletonizeApi, EVPairReductionWorks) {
  const Cloud cloud = TubeScan(20000);
  SkeletonizeOptions o;
  o.reduction = SkeletonizeOptions::Reduction::kEVPairs;
  auto r = skeletonize(View(cloud), o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectWellFormed(*r);
  EXPECT_GT(r->stats.e_merges + r->stats.v_merges, 0u);
  EXPECT_EQ(r->stats.reduced_vertices + r->stats.e_merges + r->stats.v_merges, r->stats.graph_vertices);
  EXPECT_GE(r->nodes.size(), 2u);
  // The default reduction does no E/V merges.
  auto slabs = skeletonize(View(cloud));
  ASSERT_TRUE(slabs.ok());
  EXPECT_EQ(slabs->stats.e_merges + slabs->stats.v_merges, 0u);
}

// ---- Cancellation and progress ---------------------------------------------

TEST(SkeletonizeApi, CancelBeforeRun) {
  const Cloud cloud = TubeScan(5000);
  RunControl control;
  control.Cancel();
  EXPECT_EQ(skeletonize(View(cloud), {}, &control).status().code(), absl::StatusCode::kCancelled);
  SkeletonizeOptions raw;
  raw.raw = true;
  EXPECT_EQ(skeletonize(View(cloud), raw, &control).status().code(), absl::StatusCode::kCancelled);
}

Cloud LargeCylinder(std::size_t n) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0, 1);
  Cloud c;
  c.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2 * M_PI * u(rng);
    c.push_back(float(std::cos(phi)));
    c.push_back(float(std::sin(phi)));
    c.push_back(float(20 * u(rng)));
  }
  return c;
}

TEST(SkeletonizeApi, CancelFromAnotherThreadDuringALargeRun) {
  const Cloud cloud = LargeCylinder(2000000);
  std::promise<void> started, cancelled;
  std::shared_future<void> cancelled_f = cancelled.get_future().share();
  std::atomic<bool> first{true};
  RunControl control([&](Phase, double) {
    // On the first report (end of validation), hand over to the other thread
    // and wait until it has cancelled: the run is then certainly in flight.
    if (first.exchange(false)) {
      started.set_value();
      cancelled_f.wait();
    }
  });
  std::thread canceller([&] {
    started.get_future().wait();
    control.Cancel();
    cancelled.set_value();
  });
  auto r = skeletonize(View(cloud), {}, &control);
  canceller.join();
  EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled) << r.status();
}

TEST(SkeletonizeApi, CancelFromAnotherThreadWhileRunning) {
  // No hand-over: cancel as soon as the octree phase has reported. Whatever
  // the timing, the run ends (status only).
  const Cloud cloud = LargeCylinder(2000000);
  std::promise<void> octree_done;
  std::atomic<bool> signalled{false};
  RunControl control([&](Phase phase, double) {
    if (phase >= Phase::kOctree && !signalled.exchange(true)) octree_done.set_value();
  });
  std::thread canceller([&] {
    octree_done.get_future().wait();
    control.Cancel();
  });
  SkeletonizeOptions o;
  o.raw = true;
  o.reduction = SkeletonizeOptions::Reduction::kEVPairs;
  o.max_points_per_leaf = 8;  // a large graph: the reduction takes a while
  auto r = skeletonize(View(cloud), o, &control);
  canceller.join();
  EXPECT_TRUE(r.ok() || r.status().code() == absl::StatusCode::kCancelled) << r.status();
  EXPECT_TRUE(control.cancelled());
}

TEST(SkeletonizeApi, ProgressPhasesInOrder) {
  const Cloud cloud = TubeScan(20000);
  for (bool raw : {false, true}) {
    SCOPED_TRACE(raw);
    std::vector<std::pair<Phase, double>> reports;
    RunControl control([&](Phase phase, double fraction) { reports.push_back({phase, fraction}); });
    SkeletonizeOptions o;
    o.raw = raw;
    o.max_points_per_leaf = raw ? 6 : 0;  // many merges: intermediate reduce reports
    auto r = skeletonize(View(cloud), o, &control);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_FALSE(reports.empty());
    std::vector<bool> seen(5, false);
    for (std::size_t i = 0; i < reports.size(); ++i) {
      const auto [phase, fraction] = reports[i];
      EXPECT_GE(fraction, 0);
      EXPECT_LE(fraction, 1);
      seen[int(phase)] = true;
      if (i > 0) {
        EXPECT_GE(int(phase), int(reports[i - 1].first)) << "report " << i;
        if (phase == reports[i - 1].first) {
          EXPECT_GE(fraction, reports[i - 1].second) << "report " << i;
        }
      }
    }
    for (int p = 0; p < 5; ++p) EXPECT_TRUE(seen[p]) << "phase " << PhaseName(Phase(p));
    EXPECT_EQ(reports.back().first, Phase::kRefine);
    EXPECT_EQ(reports.back().second, 1);
  }
}

TEST(SkeletonizeApi, PhaseNames) {
  EXPECT_EQ(PhaseName(Phase::kOctree), "octree");
  EXPECT_EQ(PhaseName(Phase::kGraph), "graph");
  for (int p = 0; p < 5; ++p) EXPECT_FALSE(PhaseName(Phase(p)).empty());
}

// ---- Determinism -------------------------------------------------------------

void ExpectIdentical(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      // Bit-exact.
      EXPECT_EQ(a.nodes[i].position[k], b.nodes[i].position[k]) << "node " << i << " axis " << k;
    }
    EXPECT_EQ(a.nodes[i].weight, b.nodes[i].weight) << "node " << i;
    EXPECT_EQ(a.nodes[i].radius, b.nodes[i].radius) << "node " << i;
  }
  EXPECT_EQ(a.edges, b.edges);
}

TEST(SkeletonizeApi, ShuffledInputGivesTheSameSkeleton) {
  struct Case {
    synthetic::Shape shape;
    bool raw;
    SkeletonizeOptions::Reduction reduction;
  };
  const Case cases[] = {
      {synthetic::Shape::kTube, false, SkeletonizeOptions::Reduction::kGeodesicSlabs},
      {synthetic::Shape::kY, false, SkeletonizeOptions::Reduction::kGeodesicSlabs},
      {synthetic::Shape::kGenus2, false, SkeletonizeOptions::Reduction::kGeodesicSlabs},
      {synthetic::Shape::kY, false, SkeletonizeOptions::Reduction::kEVPairs},
      {synthetic::Shape::kRing, true, SkeletonizeOptions::Reduction::kEVPairs},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(synthetic::ShapeName(c.shape)) + (c.raw ? " raw" : "") +
                 (c.reduction == SkeletonizeOptions::Reduction::kEVPairs ? " ev" : " slabs"));
    synthetic::ScanOptions so;
    so.points = 20000;
    so.seed = 4;
    so.noise = 0.05;
    so.outliers = 0.005;
    const Cloud cloud = synthetic::GenerateScan(c.shape, so).xyz;
    std::vector<std::uint32_t> perm;
    const Cloud shuffled = testing_util::Shuffled(cloud, 99, &perm);
    SkeletonizeOptions o;
    o.raw = c.raw;
    o.reduction = c.reduction;
    o.compute_labels = true;
    auto a = skeletonize(View(cloud), o);
    auto b = skeletonize(View(shuffled), o);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    ExpectIdentical(*a, *b);
    // Labels follow their points.
    ASSERT_EQ(b->point_labels.size(), perm.size());
    std::size_t mismatched = 0;
    for (std::size_t i = 0; i < perm.size(); ++i) mismatched += b->point_labels[i] != a->point_labels[perm[i]];
    EXPECT_EQ(mismatched, 0u);
    // And a second run on the same input is identical too.
    auto again = skeletonize(View(cloud), o);
    ASSERT_TRUE(again.ok());
    ExpectIdentical(*a, *again);
    EXPECT_EQ(a->point_labels, again->point_labels);
  }
}

TEST(SkeletonizeApi, RunFromAnotherThreadIsIdentical) {
  const Cloud cloud = TubeScan(20000, 6, synthetic::Shape::kY);
  auto a = skeletonize(View(cloud));
  absl::StatusOr<Skeleton> b;
  std::thread t([&] { b = skeletonize(View(cloud)); });
  t.join();
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  ExpectIdentical(*a, *b);
}

}  // namespace
}  // namespace ogskel
