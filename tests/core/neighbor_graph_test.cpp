// Neighbour graph (neighbor_graph.h): edges equal a brute-force evaluation of
// the documented rule |p_i - p_j| <= edge_radius * max(s_i, s_j), strays and
// spacings as documented, symmetric sorted adjacency, and no edge across a gap
// wider than the rule allows.
#include "ogskel/core/neighbor_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/synthetic/shapes.h"
#include "stage_util.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

using testing_util::Cloud;
using testing_util::Vec3;
using testing_util::View;

double Dist(const Vec3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

// Upper median, as for the spacings.
double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The documented rule, evaluated on all pairs.
struct BruteForce {
  std::vector<char> stray;
  std::vector<double> spacing;
  double median = 0;
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  // Pairs within 1e-6 (relative) of the threshold, where float rounding may
  // decide either way.
  std::set<std::pair<std::uint32_t, std::uint32_t>> borderline;
};

BruteForce Evaluate(const WorkingPoints& w, const NeighborGraphOptions& o) {
  const std::size_t n = w.size();
  const std::size_t k = static_cast<std::size_t>(o.spacing_neighbors);
  BruteForce b;
  // Spacing among all samples: distance to the k-th nearest other sample.
  auto kth = [&](std::uint32_t i, const std::vector<char>* skip) {
    std::vector<double> d;
    for (std::uint32_t j = 0; j < n; ++j) {
      if (j != i && !(skip && (*skip)[j])) d.push_back(Dist(w.position[i], w.position[j]));
    }
    if (d.empty()) return 0.0;
    const std::size_t at = std::min(k, d.size()) - 1;
    std::nth_element(d.begin(), d.begin() + at, d.end());
    return d[at];
  };
  std::vector<double> all(n);
  for (std::uint32_t i = 0; i < n; ++i) all[i] = kth(i, nullptr);
  b.stray.assign(n, 0);
  if (o.stray_factor > 0 && n > k + 1) {
    const double m = Median(all);
    for (std::uint32_t i = 0; i < n; ++i) b.stray[i] = all[i] > o.stray_factor * m;
  }
  // Local strays: spacing above local_stray_factor times the (upper) median
  // spacing of the k nearest other samples.
  if (o.local_stray_factor > 0 && n > k + 1) {
    std::vector<char> local(n, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
      if (b.stray[i]) continue;
      std::vector<std::pair<double, std::uint32_t>> by_distance;
      for (std::uint32_t j = 0; j < n; ++j) {
        if (j != i) by_distance.push_back({Dist(w.position[i], w.position[j]), j});
      }
      std::partial_sort(by_distance.begin(), by_distance.begin() + k, by_distance.end());
      std::vector<double> theirs;
      for (std::size_t t = 0; t < k; ++t) theirs.push_back(all[by_distance[t].second]);
      local[i] = all[i] > o.local_stray_factor * Median(theirs);
    }
    for (std::uint32_t i = 0; i < n; ++i) b.stray[i] |= local[i];
  }
  b.spacing.assign(n, 0);
  std::vector<double> kept;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (b.stray[i]) continue;
    b.spacing[i] = kth(i, &b.stray);
    kept.push_back(b.spacing[i]);
  }
  b.median = Median(kept);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = i + 1; j < n; ++j) {
      if (b.stray[i] || b.stray[j]) continue;
      const double d = Dist(w.position[i], w.position[j]);
      const double limit = o.edge_radius * std::max(b.spacing[i], b.spacing[j]);
      if (std::abs(d - limit) <= 1e-6 * limit) b.borderline.insert({i, j});
      if (d <= limit) b.edges.insert({i, j});
    }
  }
  return b;
}

struct GraphCase {
  std::string name;
  Cloud cloud;
};

std::vector<GraphCase> Clouds() {
  std::vector<GraphCase> cases;
  synthetic::ScanOptions so;
  so.points = 2500;
  so.seed = 41;
  cases.push_back({"tube_scan", synthetic::GenerateScan(synthetic::Shape::kTube, so).xyz});
  so.noise = 0.1;
  so.outliers = 0.02;
  cases.push_back({"y_noise_outliers", synthetic::GenerateScan(synthetic::Shape::kY, so).xyz});
  so = {};
  so.points = 2500;
  so.seed = 42;
  so.density_gradient = 4;
  cases.push_back({"ring_density", synthetic::GenerateScan(synthetic::Shape::kRing, so).xyz});
  cases.push_back({"uniform_volume", testing_util::UniformCloud(2000, 43)});
  cases.push_back({"clustered", testing_util::ClusteredCloud(2000, 44)});
  return cases;
}

void ExpectWellFormed(const NeighborGraph& g, const WorkingPoints& w) {
  const std::size_t n = w.size();
  ASSERT_EQ(g.size(), n);
  ASSERT_EQ(g.stray.size(), n);
  ASSERT_EQ(g.offset.size(), n + 1);
  ASSERT_EQ(g.offset.front(), 0u);
  ASSERT_EQ(g.offset.back(), g.neighbor.size());
  ASSERT_EQ(g.length.size(), g.neighbor.size());
  EXPECT_GT(g.median_spacing, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    ASSERT_LE(g.offset[i], g.offset[i + 1]);
    if (g.stray[i]) {
      EXPECT_EQ(g.degree(i), 0u) << "stray " << i << " has edges";
      EXPECT_EQ(g.spacing[i], 0);
    }
    for (std::uint32_t e = g.offset[i]; e < g.offset[i + 1]; ++e) {
      const std::uint32_t j = g.neighbor[e];
      ASSERT_LT(j, n);
      EXPECT_NE(j, i) << "self loop";
      if (e > g.offset[i]) {
        EXPECT_LT(g.neighbor[e - 1], j) << "row " << i << " not sorted or not unique";
      }
      EXPECT_FLOAT_EQ(g.length[e], float(Dist(w.position[i], w.position[j])));
      // Symmetric: i is in j's list, with the same length.
      const auto* begin = g.neighbor.data() + g.offset[j];
      const auto* end = g.neighbor.data() + g.offset[j + 1];
      const auto* it = std::lower_bound(begin, end, i);
      ASSERT_TRUE(it != end && *it == i) << "edge " << i << " - " << j << " only one way";
      EXPECT_EQ(g.length[it - g.neighbor.data()], g.length[e]);
    }
  }
}

std::set<std::pair<std::uint32_t, std::uint32_t>> EdgesOf(const NeighborGraph& g) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> got;
  for (std::uint32_t i = 0; i < g.size(); ++i) {
    for (std::uint32_t e = g.offset[i]; e < g.offset[i + 1]; ++e) {
      if (i < g.neighbor[e]) got.insert({i, g.neighbor[e]});
    }
  }
  return got;
}

// Compares the graph with the brute-force rule: strays, spacings, median and
// edges (pairs at the threshold within rounding may go either way).
void ExpectRule(const testing_util::Stages& s, const NeighborGraphOptions& o) {
  ExpectWellFormed(s.graph, s.points);
  const BruteForce want = Evaluate(s.points, o);
  EXPECT_EQ(s.graph.stray, want.stray);
  for (std::uint32_t i = 0; i < s.points.size(); ++i) {
    EXPECT_NEAR(s.graph.spacing[i], want.spacing[i], 1e-6 * (1 + want.spacing[i])) << "sample " << i;
  }
  EXPECT_NEAR(s.graph.median_spacing, want.median, 1e-6 * want.median);
  const auto got = EdgesOf(s.graph);
  std::size_t missing = 0, extra = 0;
  for (const auto& e : want.edges) {
    if (got.count(e) || want.borderline.count(e)) continue;
    if (++missing <= 3) {
      ADD_FAILURE() << "missing edge " << e.first << " - " << e.second << " (length "
                    << Dist(s.points.position[e.first], s.points.position[e.second]) << ", spacings "
                    << want.spacing[e.first] << ", " << want.spacing[e.second] << ")";
    }
  }
  for (const auto& e : got) {
    if (!want.edges.count(e) && !want.borderline.count(e)) ++extra;
  }
  EXPECT_EQ(missing, 0u) << "of " << want.edges.size() << " edges the rule gives";
  EXPECT_EQ(extra, 0u) << "of " << got.size() << " edges in the graph";
}

// The rule as neighbor_graph.h states it, "|p_i - p_j| <= edge_radius *
// max(s_i, s_j)", on all pairs, for the default options and others.
TEST(NeighborGraph, EdgesEqualTheDocumentedRuleByBruteForce) {
  for (const GraphCase& c : Clouds()) {
    SCOPED_TRACE(c.name);
    ExpectRule(testing_util::Prepare(c.cloud), NeighborGraphOptions{});
  }
  synthetic::ScanOptions so;
  so.points = 3000;
  so.seed = 47;
  so.noise = 0.05;
  const Cloud tube = synthetic::GenerateScan(synthetic::Shape::kTube, so).xyz;
  for (const auto& [k, radius] : {std::pair{4, 0.8}, std::pair{8, 2.0}, std::pair{16, 1.0}, std::pair{2, 1.2}}) {
    SCOPED_TRACE("k " + std::to_string(k) + " radius " + std::to_string(radius));
    NeighborGraphOptions o;
    o.spacing_neighbors = k;
    o.edge_radius = radius;
    ExpectRule(testing_util::Prepare(tube, {}, o), o);
  }
}

TEST(NeighborGraph, StrayPointsInTheAirAreFound) {
  // A sphere of 3000 samples and 30 isolated points far from it and from
  // each other.
  std::mt19937_64 rng(45);
  std::normal_distribution<double> g(0, 1);
  std::vector<Vec3> pos;
  for (int i = 0; i < 3000; ++i) {
    Vec3 v{g(rng), g(rng), g(rng)};
    const double r = std::hypot(v[0], v[1], v[2]);
    for (double& x : v) x /= r;
    pos.push_back(v);
  }
  for (int i = 0; i < 30; ++i) pos.push_back({3.0 + 2.0 * i, 5.0 * (i % 2), -4.0});
  const WorkingPoints w = testing_util::HandPoints(pos);
  auto graph = BuildNeighborGraph(w, NeighborGraphOptions{}, nullptr);
  ASSERT_TRUE(graph.ok()) << graph.status();
  ExpectWellFormed(*graph, w);
  for (std::uint32_t i = 0; i < 3000; ++i) EXPECT_FALSE(graph->stray[i]) << "surface sample " << i;
  for (std::uint32_t i = 3000; i < 3030; ++i) EXPECT_TRUE(graph->stray[i]) << "isolated sample " << i;
  // stray_factor = 0 and local_stray_factor = 0 keep them (with edges among
  // themselves only when close).
  NeighborGraphOptions keep;
  keep.stray_factor = 0;
  keep.local_stray_factor = 0;
  auto all = BuildNeighborGraph(w, keep, nullptr);
  ASSERT_TRUE(all.ok());
  for (char s : all->stray) EXPECT_FALSE(s);
}

// Two parallel square grids (pitch h = 0.1, 30 x 30) a distance `gap` apart.
// Inside a grid the 8th neighbour is at h sqrt(2) (spacing 0.141, reach 0.17);
// at a corner it is at most 2 h sqrt(2) within its own grid (reach <= 0.34).
std::vector<Vec3> TwoSheets(double gap, double h = 0.1, int n = 30) {
  std::vector<Vec3> pos;
  for (double z : {0.0, gap}) {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) pos.push_back({h * i, h * j, z});
    }
  }
  return pos;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> EdgesAcross(const NeighborGraph& g,
                                                                  const WorkingPoints& w) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> across;
  for (std::uint32_t i = 0; i < w.size(); ++i) {
    for (std::uint32_t e = g.offset[i]; e < g.offset[i + 1]; ++e) {
      const std::uint32_t j = g.neighbor[e];
      if (i < j && (w.position[i][2] == 0) != (w.position[j][2] == 0)) across.push_back({i, j});
    }
  }
  return across;
}

// NeighborGraphOptions::local_stray_factor: a point floating midway between
// two sheets 0.6 apart (pitch 0.1, spacing 0.141) has its 8 nearest 0.308 away,
// 4 on each sheet. That is under 3 median spacings (0.424), so the global test
// keeps it, and its edge reach (1.2 x 0.308) joins it to both sheets. Its
// spacing is 2.2 times its neighbours', so the local test drops it.
TEST(NeighborGraph, APointFloatingBetweenTwoSheetsIsALocalStray) {
  std::vector<Vec3> pos = TwoSheets(0.6);
  const std::uint32_t floater = static_cast<std::uint32_t>(pos.size());
  pos.push_back({1.45, 1.45, 0.3});
  const WorkingPoints w = testing_util::HandPoints(pos);
  auto joined_sheets = [&](const NeighborGraph& g) {
    for (std::uint32_t e = g.offset[floater]; e < g.offset[floater + 1]; ++e) {
      for (std::uint32_t f = e + 1; f < g.offset[floater + 1]; ++f) {
        if ((w.position[g.neighbor[e]][2] == 0) != (w.position[g.neighbor[f]][2] == 0)) return true;
      }
    }
    return false;
  };
  NeighborGraphOptions global_only;
  global_only.local_stray_factor = 0;
  auto kept = BuildNeighborGraph(w, global_only, nullptr);
  ASSERT_TRUE(kept.ok()) << kept.status();
  ExpectWellFormed(*kept, w);
  EXPECT_FALSE(kept->stray[floater]);
  EXPECT_NEAR(kept->spacing[floater], std::hypot(0.05, 0.05, 0.3), 1e-9);
  EXPECT_TRUE(joined_sheets(*kept)) << "the floating point should join the sheets without the local test";

  auto g = BuildNeighborGraph(w, NeighborGraphOptions{}, nullptr);
  ASSERT_TRUE(g.ok()) << g.status();
  ExpectWellFormed(*g, w);
  EXPECT_TRUE(g->stray[floater]);
  EXPECT_EQ(g->degree(floater), 0u);
  for (std::uint32_t i = 0; i < floater; ++i) EXPECT_FALSE(g->stray[i]) << "sheet sample " << i;
  EXPECT_TRUE(EdgesAcross(*g, w).empty());
}

TEST(NeighborGraph, NoEdgeAcrossAGapWiderThanTheRuleAllows) {
  const double inner_spacing = 0.1 * std::sqrt(2.0);
  // Wider than any sample's reach: no edge across at all.
  for (double gap : {0.35, 0.5}) {
    SCOPED_TRACE("gap " + std::to_string(gap));
    const WorkingPoints w = testing_util::HandPoints(TwoSheets(gap));
    auto g = BuildNeighborGraph(w, NeighborGraphOptions{}, nullptr);
    ASSERT_TRUE(g.ok());
    ExpectWellFormed(*g, w);
    EXPECT_TRUE(EdgesAcross(*g, w).empty());
    EXPECT_NEAR(g->median_spacing, inner_spacing, 1e-6);
    EXPECT_EQ(g->degree(15 * 30 + 15), 8u);  // its 4 + 4 grid neighbours
  }
  // Wider than an inner sample's reach (0.17), not a border sample's: edges
  // across only where one end has the wider spacing of the border.
  {
    const WorkingPoints w = testing_util::HandPoints(TwoSheets(0.2));
    auto g = BuildNeighborGraph(w, NeighborGraphOptions{}, nullptr);
    ASSERT_TRUE(g.ok());
    for (const auto& [i, j] : EdgesAcross(*g, w)) {
      EXPECT_GT(std::max(g->spacing[i], g->spacing[j]), inner_spacing * (1 + 1e-6))
          << "inner samples " << i << " and " << j << " joined across the gap";
    }
    EXPECT_EQ(g->degree(15 * 30 + 15), 8u);
  }
  // Control: a gap well under the reach is crossed everywhere.
  const WorkingPoints close = testing_util::HandPoints(TwoSheets(0.05));
  auto g = BuildNeighborGraph(close, NeighborGraphOptions{}, nullptr);
  ASSERT_TRUE(g.ok());
  EXPECT_GE(EdgesAcross(*g, close).size(), 900u);
}

TEST(NeighborGraph, NoEdgeIsLongerThanTheRuleAllows) {
  for (const GraphCase& c : Clouds()) {
    SCOPED_TRACE(c.name);
    const testing_util::Stages s = testing_util::Prepare(c.cloud);
    for (std::uint32_t i = 0; i < s.points.size(); ++i) {
      for (std::uint32_t e = s.graph.offset[i]; e < s.graph.offset[i + 1]; ++e) {
        const std::uint32_t j = s.graph.neighbor[e];
        EXPECT_LE(s.graph.length[e], 1.2 * std::max(s.graph.spacing[i], s.graph.spacing[j]) * (1 + 1e-6));
      }
    }
  }
}

TEST(NeighborGraph, AllSamplesEqualOrTooFewAreStillAGraph) {
  // One sample, two samples, and three coincident ones: no error.
  for (const std::vector<Vec3>& pos :
       {std::vector<Vec3>{{1, 2, 3}}, std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}},
        std::vector<Vec3>{{5, 5, 5}, {5, 5, 5}, {5, 5, 5}}}) {
    SCOPED_TRACE(pos.size());
    const WorkingPoints w = testing_util::HandPoints(pos);
    auto g = BuildNeighborGraph(w, NeighborGraphOptions{}, nullptr);
    ASSERT_TRUE(g.ok()) << g.status();
    ExpectWellFormed(*g, w);
  }
}

TEST(NeighborGraph, Cancelled) {
  const testing_util::Stages s = testing_util::Prepare(testing_util::UniformCloud(2000, 46));
  RunControl control;
  control.Cancel();
  EXPECT_EQ(BuildNeighborGraph(s.points, NeighborGraphOptions{}, &control).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ogskel
