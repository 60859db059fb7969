// Octree graph (the paper's, raw mode): face adjacency against brute force, moments, the
// connection terms and criterion of paper Eq. 2.2.
#include "ogskel/core/octree_graph.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/core/octree.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

using testing_util::Cloud;
using testing_util::View;
using Points = std::vector<std::array<double, 3>>;

Octree Build(const Cloud& cloud, std::uint32_t k) {
  auto tree = BuildOctree(View(cloud), OctreeOptions{k, 20}, nullptr);
  EXPECT_TRUE(tree.ok()) << tree.status();
  return tree.ok() ? *std::move(tree) : Octree{};
}

// Relation of two leaf cubes (closed boxes in finest grid units).
struct Contact {
  bool face = false;     // share a face patch of positive area
  int face_label = -1;   // label from the first towards the second
};

Contact Relate(const OctreeLeaf& a, const OctreeLeaf& b) {
  Contact c;
  std::int64_t lo1[3], hi1[3], lo2[3], hi2[3];
  for (int k = 0; k < 3; ++k) {
    lo1[k] = a.corner[k];
    hi1[k] = lo1[k] + a.span();
    lo2[k] = b.corner[k];
    hi2[k] = lo2[k] + b.span();
  }
  for (int axis = 0; axis < 3; ++axis) {
    int overlap = 0;
    for (int k = 0; k < 3; ++k) {
      if (k != axis) overlap += (lo1[k] < hi2[k] && lo2[k] < hi1[k]);
    }
    if (overlap != 2) continue;
    if (hi1[axis] == lo2[axis]) {
      c.face = true;
      c.face_label = 2 * axis;  // +axis
    } else if (hi2[axis] == lo1[axis]) {
      c.face = true;
      c.face_label = 2 * axis + 1;  // -axis
    }
  }
  return c;
}

struct GraphCase {
  std::string name;
  Cloud cloud;
  std::uint32_t k;
};

std::vector<GraphCase> GraphClouds() {
  std::vector<GraphCase> cases;
  cases.push_back({"uniform", testing_util::UniformCloud(3000, 21), 6});
  cases.push_back({"clustered", testing_util::ClusteredCloud(4000, 22), 3});
  cases.push_back({"clustered_k1", testing_util::ClusteredCloud(700, 23), 1});
  cases.push_back({"duplicates", testing_util::DuplicatesCloud(300, 20, 24), 4});
  // A sphere shell: leaves of the surface beside empty space.
  cases.push_back({"sphere", [] {
                     std::mt19937_64 rng(25);
                     std::normal_distribution<double> g(0, 1);
                     Cloud c;
                     for (int i = 0; i < 3000; ++i) {
                       double v[3] = {g(rng), g(rng), g(rng)};
                       const double r = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                       for (double x : v) c.push_back(float(x / r));
                     }
                     return c;
                   }(),
                   8});
  // Exponentially graded density along x: many leaf sizes side by side.
  cases.push_back({"graded", [] {
                     std::mt19937_64 rng(26);
                     std::uniform_real_distribution<double> u(0, 1);
                     Cloud c;
                     for (int i = 0; i < 4000; ++i) {
                       c.push_back(float(std::pow(u(rng), 6)));
                       c.push_back(float(u(rng)));
                       c.push_back(float(u(rng)));
                     }
                     return c;
                   }(),
                   4});
  cases.push_back({"two_points", testing_util::UniformCloud(2, 27), 1});
  return cases;
}

TEST(FaceAdjacentLeaves, EqualsBruteForce) {
  bool saw_mixed_sizes = false;
  for (const GraphCase& c : GraphClouds()) {
    SCOPED_TRACE(c.name);
    const Octree tree = Build(c.cloud, c.k);
    const std::size_t l = tree.leaves.size();
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> expected;  // (min, max) -> label min->max
    for (std::uint32_t i = 0; i < l; ++i) {
      for (std::uint32_t j = i + 1; j < l; ++j) {
        const Contact ct = Relate(tree.leaves[i], tree.leaves[j]);
        if (ct.face) expected[{i, j}] = ct.face_label;
      }
    }
    const std::vector<FaceAdjacency> got = FaceAdjacentLeaves(tree);
    std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
    for (const FaceAdjacency& e : got) {
      ASSERT_NE(e.from, e.to);
      ASSERT_LT(e.from, l);
      ASSERT_LT(e.to, l);
      const auto key = std::minmax(e.from, e.to);
      ASSERT_TRUE(listed.insert(key).second) << "pair listed twice: " << e.from << " " << e.to;
      auto it = expected.find(key);
      ASSERT_NE(it, expected.end()) << "not face-adjacent: " << e.from << " " << e.to;
      const int label_min_to_max = it->second;
      const int want = e.from < e.to ? label_min_to_max : OppositeLabel(label_min_to_max);
      EXPECT_EQ(int(e.label), want) << e.from << " -> " << e.to;
      // From the smaller leaf; equal sizes from the lower-coordinate one.
      const OctreeLeaf &a = tree.leaves[e.from], &b = tree.leaves[e.to];
      EXPECT_LE(a.span(), b.span());
      if (a.span() == b.span()) {
        EXPECT_EQ(e.label & 1, 0) << "equal sizes listed from above";
      }
      if (a.span() != b.span()) saw_mixed_sizes = true;
    }
    EXPECT_EQ(listed.size(), expected.size()) << "missing face adjacencies";
  }
  EXPECT_TRUE(saw_mixed_sizes) << "the clouds did not exercise leaves of different sizes";
}

CellMoments DirectMoments(const Points& pts) {
  CellMoments m;
  m.count = double(pts.size());
  if (pts.empty()) return m;
  for (const auto& p : pts) {
    for (int a = 0; a < 3; ++a) m.mean[a] += p[a];
  }
  for (double& v : m.mean) v /= m.count;
  const int idx[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (const auto& p : pts) {
    for (int k = 0; k < 6; ++k) {
      m.cov[k] += (p[idx[k][0]] - m.mean[idx[k][0]]) * (p[idx[k][1]] - m.mean[idx[k][1]]);
    }
  }
  for (double& v : m.cov) v /= m.count;
  return m;
}

Points Box(std::size_t n, std::array<double, 3> lo, std::array<double, 3> hi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Points pts(n);
  for (auto& p : pts) {
    for (int a = 0; a < 3; ++a) p[a] = lo[a] + (hi[a] - lo[a]) * u(rng);
  }
  return pts;
}

void ExpectMomentsNear(const CellMoments& got, const CellMoments& want, double tol) {
  EXPECT_DOUBLE_EQ(got.count, want.count);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(got.mean[a], want.mean[a], tol * (1 + std::abs(want.mean[a])));
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(got.cov[k], want.cov[k], tol * (1 + std::abs(want.cov[k])));
}

TEST(CellMoments, MergeEqualsMomentsOfTheUnion) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Points a = Box(37 * seed, {0, 0, 0}, {1, 2, 0.5}, seed);
    const Points b = Box(11 + seed, {3, -1, 2}, {3.5, 4, 2.1}, 100 + seed);
    Points u = a;
    u.insert(u.end(), b.begin(), b.end());
    ExpectMomentsNear(CellMoments::Merge(DirectMoments(a), DirectMoments(b)), DirectMoments(u), 1e-12);
    ExpectMomentsNear(CellMoments::Merge(DirectMoments(b), DirectMoments(a)), DirectMoments(u), 1e-12);
  }
  // The covariance picks up the spread between two single points.
  const CellMoments one = DirectMoments({{0, 0, 0}});
  const CellMoments two = DirectMoments({{2, 4, 0}});
  const CellMoments m = CellMoments::Merge(one, two);
  EXPECT_DOUBLE_EQ(m.mean[0], 1);
  EXPECT_DOUBLE_EQ(m.mean[1], 2);
  EXPECT_DOUBLE_EQ(m.cov[0], 1);  // xx
  EXPECT_DOUBLE_EQ(m.cov[1], 2);  // xy
  EXPECT_DOUBLE_EQ(m.cov[3], 4);  // yy
  EXPECT_DOUBLE_EQ(m.cov[5], 0);  // zz
  // Empty sets are neutral.
  const CellMoments empty;
  ExpectMomentsNear(CellMoments::Merge(empty, two), two, 0);
  ExpectMomentsNear(CellMoments::Merge(two, empty), two, 0);
}

TEST(CellMoments, VarianceAlongMatchesDirectProjection) {
  const Points pts = Box(500, {-1, 0, 2}, {1, 3, 2.5}, 8);
  const CellMoments m = DirectMoments(pts);
  const std::array<double, 3> u = {0.48, -0.6, 0.64};  // unit
  double want = 0;
  for (const auto& p : pts) {
    const double d = (p[0] - m.mean[0]) * u[0] + (p[1] - m.mean[1]) * u[1] + (p[2] - m.mean[2]) * u[2];
    want += d * d;
  }
  want /= double(pts.size());
  EXPECT_NEAR(m.VarianceAlong(u), want, 1e-12 * want);
}

// d1, d2, d12 straight from their definition, point by point.
ConnectionTerms DirectTerms(const Points& a, const Points& b) {
  const CellMoments ma = DirectMoments(a), mb = DirectMoments(b);
  std::array<double, 3> u, mid;
  double len = 0;
  for (int k = 0; k < 3; ++k) {
    u[k] = mb.mean[k] - ma.mean[k];
    mid[k] = (ma.mean[k] + mb.mean[k]) / 2;
    len += u[k] * u[k];
  }
  len = std::sqrt(len);
  for (double& x : u) x /= len;
  auto msd = [&](const Points& pts, const std::array<double, 3>& o) {
    double s = 0;
    for (const auto& p : pts) {
      const double d = (p[0] - o[0]) * u[0] + (p[1] - o[1]) * u[1] + (p[2] - o[2]) * u[2];
      s += d * d;
    }
    return s;
  };
  ConnectionTerms t;
  t.d1 = msd(a, ma.mean) / double(a.size());
  t.d2 = msd(b, mb.mean) / double(b.size());
  t.d12 = (msd(a, mid) + msd(b, mid)) / double(a.size() + b.size());
  return t;
}

TEST(ConnectionTerms, EqualDirectPerPointComputation) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> off(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    const double base = trial < 10 ? 0 : 1000;  // also far from the origin
    const Points a = Box(50 + 13 * trial, {base, base, base}, {base + 1, base + 1, base + 1}, 200 + trial);
    const Points b = Box(7 + 5 * trial, {base + 1 + off(rng), base + off(rng), base}, {base + 2, base + 1, base + 1.3},
                         300 + trial);
    const ConnectionTerms want = DirectTerms(a, b);
    const ConnectionTerms got = ComputeConnectionTerms(DirectMoments(a), DirectMoments(b), 0);
    EXPECT_NEAR(got.d1, want.d1, 1e-9 * want.d1);
    EXPECT_NEAR(got.d2, want.d2, 1e-9 * want.d2);
    EXPECT_NEAR(got.d12, want.d12, 1e-9 * want.d12);
  }
}

TEST(ConnectionTerms, CoincidentCentroidsUseFallbackAxis) {
  CellMoments a, b;
  a.count = 3;
  b.count = 1;
  a.mean = b.mean = {1, 2, 3};
  a.cov = {1, 0.5, 0.25, 2, 0.1, 3};
  b.cov = {4, 0, 0, 5, 0, 6};
  for (int axis = 0; axis < 3; ++axis) {
    const int diag[3] = {0, 3, 5};
    const ConnectionTerms t = ComputeConnectionTerms(a, b, axis);
    EXPECT_DOUBLE_EQ(t.d1, a.cov[diag[axis]]);
    EXPECT_DOUBLE_EQ(t.d2, b.cov[diag[axis]]);
    EXPECT_DOUBLE_EQ(t.d12, (3 * a.cov[diag[axis]] + b.cov[diag[axis]]) / 4);
  }
}

ConnectionTerms TermsOf(const Points& a, const Points& b) {
  return ComputeConnectionTerms(DirectMoments(a), DirectMoments(b), 0);
}

TEST(ConnectionCriterion, UniformNeighbouringCellsConnectWithMargin) {
  const Points a = Box(4000, {0, 0, 0}, {1, 1, 1}, 41);
  const Points b = Box(4000, {1, 0, 0}, {2, 1, 1}, 42);
  const ConnectionTerms t = TermsOf(a, b);
  // The notes: d1 = d2 = w^2/12, d12 = w^2/3, a 4x margin under the bound.
  EXPECT_NEAR(t.d1, 1.0 / 12, 0.01);
  EXPECT_NEAR(t.d2, 1.0 / 12, 0.01);
  EXPECT_NEAR(t.d12, 1.0 / 3, 0.02);
  EXPECT_TRUE(ConnectionCriterion(t, 0, 0));
  EXPECT_NEAR(std::min(t.d1, t.d2) / (t.d12 / 16), 4.0, 0.4);
  // Also along y and z.
  EXPECT_TRUE(ConnectionCriterion(TermsOf(a, Box(4000, {0, 1, 0}, {1, 2, 1}, 43)), 0, 0));
  EXPECT_TRUE(ConnectionCriterion(TermsOf(a, Box(4000, {0, 0, -1}, {1, 1, 0}, 44)), 0, 0));
}

TEST(ConnectionCriterion, ParallelSheetsAndGapsDoNotConnect) {
  const double floor = std::pow(0.144337567, 2);  // default floor, unit cells
  // Two sheets perpendicular to the cell axis, each in its own cell.
  const Points s1 = Box(2000, {0.1, 0, 0}, {0.1, 1, 1}, 51);
  const Points s2 = Box(2000, {1.9, 0, 0}, {1.9, 1, 1}, 52);
  EXPECT_FALSE(ConnectionCriterion(TermsOf(s1, s2), 0, 0));
  EXPECT_FALSE(ConnectionCriterion(TermsOf(s1, s2), floor, floor));
  // Two slabs with a gap between them.
  const Points g1 = Box(2000, {0, 0, 0}, {0.25, 1, 1}, 53);
  const Points g2 = Box(2000, {1.75, 0, 0}, {2, 1, 1}, 54);
  EXPECT_FALSE(ConnectionCriterion(TermsOf(g1, g2), 0, 0));
  EXPECT_FALSE(ConnectionCriterion(TermsOf(g1, g2), floor, floor));
  // Control: the same slabs touching connect.
  const Points t1 = Box(2000, {0.75, 0, 0}, {1, 1, 1}, 55);
  const Points t2 = Box(2000, {1, 0, 0}, {1.25, 1, 1}, 56);
  EXPECT_TRUE(ConnectionCriterion(TermsOf(t1, t2), 0, 0));
}

TEST(ConnectionCriterion, DegenerateFloor) {
  const double floor = std::pow(0.144337567, 2);  // default floor, unit cells
  const Points dense = Box(3000, {0, 0, 0}, {1, 1, 1}, 61);
  const Points close = {{1.05, 0.5, 0.5}};
  const Points far = {{1.95, 0.5, 0.5}};
  const ConnectionTerms tc = TermsOf(dense, close);
  const ConnectionTerms tf = TermsOf(dense, far);
  EXPECT_EQ(tc.d2, 0);
  EXPECT_EQ(tf.d2, 0);
  EXPECT_TRUE(ConnectionCriterion(tc, floor, floor));
  EXPECT_FALSE(ConnectionCriterion(tf, floor, floor));
  // Floor 0: a d = 0 cell never connects, however close.
  EXPECT_FALSE(ConnectionCriterion(tc, 0, 0));
  EXPECT_FALSE(ConnectionCriterion(TermsOf(dense, {{1.0001, 0.5, 0.5}}), 0, 0));
  // The floor of the degenerate side is what matters.
  EXPECT_FALSE(ConnectionCriterion(tc, floor, 0));
  EXPECT_TRUE(ConnectionCriterion(tc, 0, floor));
  // A flat patch perpendicular to u has d = 0 as well.
  const Points flat = Box(500, {1.05, 0, 0}, {1.05, 1, 1}, 62);
  const ConnectionTerms tp = TermsOf(dense, flat);
  EXPECT_LT(tp.d2, 1e-3);
  EXPECT_FALSE(ConnectionCriterion(tp, 0, 0));
  EXPECT_TRUE(ConnectionCriterion(tp, floor, floor));
}

TEST(BuildOctreeGraph, VerticesMomentsAndEdgesWithoutFloor) {
  for (const GraphCase& c : GraphClouds()) {
    SCOPED_TRACE(c.name);
    const Octree tree = Build(c.cloud, c.k);
    GraphOptions options;
    options.degenerate_floor = 0;  // edges are then exactly the Eq. 2.2 passes
    auto graph = BuildOctreeGraph(tree, View(c.cloud), options, nullptr);
    ASSERT_TRUE(graph.ok()) << graph.status();
    ASSERT_EQ(graph->moments.size(), tree.leaves.size());
    ASSERT_EQ(graph->cell_width.size(), tree.leaves.size());
    for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
      const OctreeLeaf& leaf = tree.leaves[li];
      Points pts;
      for (std::uint32_t s = leaf.begin; s < leaf.end; ++s) {
        const float* p = View(c.cloud).point(tree.sorted_points[s]);
        pts.push_back({p[0], p[1], p[2]});
      }
      ExpectMomentsNear(graph->moments[li], DirectMoments(pts), 1e-9);
      EXPECT_DOUBLE_EQ(graph->cell_width[li], tree.cell_width(leaf));
    }
    const auto candidates = FaceAdjacentLeaves(tree);
    EXPECT_EQ(graph->candidate_edges, candidates.size());
    std::vector<std::pair<std::uint32_t, std::uint32_t>> want, got;
    for (const FaceAdjacency& e : candidates) {
      const ConnectionTerms t =
          ComputeConnectionTerms(graph->moments[e.from], graph->moments[e.to], LabelAxis(e.label));
      if (ConnectionCriterion(t, 0, 0)) want.push_back({e.from, e.to});
    }
    for (const FaceAdjacency& e : graph->edges) got.push_back({e.from, e.to});
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, want);
  }
}

TEST(BuildOctreeGraph, CancelledReturnsCancelled) {
  const Cloud cloud = testing_util::UniformCloud(2000, 3);
  const Octree tree = Build(cloud, 8);
  RunControl control;
  control.Cancel();
  auto graph = BuildOctreeGraph(tree, View(cloud), GraphOptions{}, &control);
  EXPECT_EQ(graph.status().code(), absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ogskel
