// Embedding (embedding.h): nodes at the point-weighted centroid of their
// samples, weights (absorbed samples included), radii, boundary nodes between
// pieces that meet, labels; and the paper's EmbedReducedGraph.
#include "ogskel/core/embedding.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include "gtest/gtest.h"
#include "inward_normals.h"  // private (core/src): the normals SimplifyLoops hands over
#include "ogskel/core/reduction.h"
#include "ogskel/core/reeb_cleanup.h"
#include "ogskel/synthetic/shapes.h"
#include "stage_util.h"
#include "surface_sides.h"  // private (core/src): the sides a run shares between stages
#include "test_clouds.h"

namespace ogskel {
namespace {

using testing_util::Cloud;
using testing_util::Vec3;
using testing_util::View;

CellMoments Weighted(const WorkingPoints& w, const std::vector<std::uint32_t>& samples) {
  CellMoments m;
  for (std::uint32_t s : samples) {
    CellMoments one;
    one.count = w.weight[s];
    one.mean = w.position[s];
    m = CellMoments::Merge(m, one);
  }
  return m;
}

// A tube of rings (radius 1, 63 samples, every 0.1 along x from 0 to 2.9)
// and one stray sample far away. Sample s stands for 1 + s % 3 input points
// (all at its position). Reeb nodes: A (x < 1), B (1 <= x < 2), C (2 <= x <
// 2.5) in a path; D (x >= 2.5) removed into C.
struct Case {
  Cloud cloud;
  Octree order;
  WorkingPoints points;
  NeighborGraph graph;
  ReebGraph reeb;
  std::uint32_t a = 0, b = 0, c = 0, d = 0, stray = 0;
  std::vector<std::uint32_t> ma, mb, mc, md;

  Case() {
    std::vector<Vec3> pos;
    for (int i = 0; i < 30; ++i) {
      for (const Vec3& p : testing_util::RingSamples({0.1 * i, 0, 0}, 1, 63, 0)) pos.push_back(p);
    }
    stray = static_cast<std::uint32_t>(pos.size());
    pos.push_back({10, 10, 10});
    points = testing_util::HandPoints(pos);
    std::uint32_t next = 0;
    for (std::uint32_t s = 0; s < pos.size(); ++s) {
      points.weight[s] = 1 + s % 3;
      points.first[s] = next;
      for (std::uint32_t k = 0; k < points.weight[s]; ++k) {
        for (double v : pos[s]) cloud.push_back(static_cast<float>(v));
      }
      next += static_cast<std::uint32_t>(points.weight[s]);
    }
    points.first[pos.size()] = next;
    order = testing_util::IdentityOrder(next);
    auto g = BuildNeighborGraph(points, NeighborGraphOptions{}, nullptr);
    EXPECT_TRUE(g.ok());
    graph = *std::move(g);
    EXPECT_TRUE(graph.stray[stray]);
    for (std::uint32_t s = 0; s < stray; ++s) {
      const double x = pos[s][0];
      (x < 1 - 1e-9 ? ma : x < 2 - 1e-9 ? mb : x < 2.5 - 1e-9 ? mc : md).push_back(s);
    }
    a = reeb.AddNode(ma, 0);
    b = reeb.AddNode(mb, 1);
    c = reeb.AddNode(mc, 2);
    d = reeb.AddNode(md, 3);
    reeb.AddEdge(a, b);
    reeb.AddEdge(b, c);
    reeb.AddEdge(c, d);
    reeb.Remove(d, c);
  }

  absl::StatusOr<Skeleton> Embed(bool boundary, bool labels) const {
    EmbeddingOptions o;
    o.boundary_nodes = boundary;
    o.medial_nodes = false;  // centroids (medial nodes: OneSided.* in topology_test.cpp)
    return EmbedReebGraph(View(cloud), order, points, graph, reeb, o, labels, nullptr);
  }

  // Samples of x with a neighbour-graph neighbour in y, and of y with one in x.
  std::vector<std::uint32_t> Boundary(const std::vector<std::uint32_t>& x,
                                      const std::vector<std::uint32_t>& y) const {
    const std::set<std::uint32_t> sx(x.begin(), x.end()), sy(y.begin(), y.end());
    std::vector<std::uint32_t> out;
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      const bool in_x = sx.count(s), in_y = sy.count(s);
      if (!in_x && !in_y) continue;
      for (std::uint32_t e = graph.offset[s]; e < graph.offset[s + 1]; ++e) {
        if ((in_x && sy.count(graph.neighbor[e])) || (in_y && sx.count(graph.neighbor[e]))) {
          out.push_back(s);
          break;
        }
      }
    }
    return out;
  }
};

void ExpectNodeOf(const SkeletonNode& n, const WorkingPoints& w, const std::vector<std::uint32_t>& members,
                  const std::vector<std::uint32_t>& absorbed) {
  const CellMoments m = Weighted(w, members);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(n.position[k], m.mean[k], 1e-12);
  double weight = m.count;
  for (std::uint32_t s : absorbed) weight += w.weight[s];
  EXPECT_EQ(n.weight, weight);
  EXPECT_NEAR(n.radius, m.SpreadAcross(), 1e-12);
}

TEST(EmbedReebGraph, NodesAtWeightedCentroidsWithBoundaryNodesBetween) {
  const Case c;
  auto sk = c.Embed(true, false);
  ASSERT_TRUE(sk.ok()) << sk.status();
  // Nodes A, B, C (in id order), then one boundary node per edge (A-B, B-C).
  ASSERT_EQ(sk->nodes.size(), 5u);
  ExpectNodeOf(sk->nodes[0], c.points, c.ma, {});
  ExpectNodeOf(sk->nodes[1], c.points, c.mb, {});
  ExpectNodeOf(sk->nodes[2], c.points, c.mc, c.md);
  // The nodes lie on the axis, in order.
  EXPECT_NEAR(sk->nodes[0].position[0], 0.45, 0.02);
  EXPECT_NEAR(sk->nodes[1].position[1], 0, 1e-9);
  EXPECT_NEAR(sk->nodes[0].radius, 1, 1e-9);
  for (int i : {3, 4}) {
    EXPECT_EQ(sk->nodes[i].weight, 0) << "boundary node " << i;
  }
  const std::vector<std::uint32_t> ab = c.Boundary(c.ma, c.mb), bc = c.Boundary(c.mb, c.mc);
  ASSERT_FALSE(ab.empty());
  ASSERT_FALSE(bc.empty());
  const CellMoments mab = Weighted(c.points, ab), mbc = Weighted(c.points, bc);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(sk->nodes[3].position[k], mab.mean[k], 1e-12);
    EXPECT_NEAR(sk->nodes[4].position[k], mbc.mean[k], 1e-12);
  }
  EXPECT_NEAR(sk->nodes[3].position[0], 0.95, 0.01);  // where x = 0.9 and 1.0 meet
  EXPECT_NEAR(sk->nodes[3].radius, std::sqrt(mab.cov[0] + mab.cov[3] + mab.cov[5]), 1e-12);
  const std::vector<std::array<std::uint32_t, 2>> edges = {{0, 3}, {1, 3}, {1, 4}, {2, 4}};
  EXPECT_EQ(sk->edges, edges);
  EXPECT_TRUE(sk->point_labels.empty());
}

TEST(EmbedReebGraph, WithoutBoundaryNodesEdgesJoinTheNodes) {
  const Case c;
  auto sk = c.Embed(false, false);
  ASSERT_TRUE(sk.ok());
  ASSERT_EQ(sk->nodes.size(), 3u);
  ExpectNodeOf(sk->nodes[2], c.points, c.mc, c.md);
  const std::vector<std::array<std::uint32_t, 2>> edges = {{0, 1}, {1, 2}};
  EXPECT_EQ(sk->edges, edges);
}

TEST(EmbedReebGraph, AnEdgeBetweenPiecesThatDoNotMeetHasNoBoundaryNode) {
  // An edge A-C as BridgeGaps would add: no neighbour-graph edge between them.
  Case c;
  c.reeb.AddEdge(c.a, c.c);
  auto sk = c.Embed(true, false);
  ASSERT_TRUE(sk.ok());
  ASSERT_EQ(sk->nodes.size(), 5u);
  const std::vector<std::array<std::uint32_t, 2>> edges = {{0, 2}, {0, 3}, {1, 3}, {1, 4}, {2, 4}};
  EXPECT_EQ(sk->edges, edges);
}

TEST(EmbedReebGraph, LabelsAndWeights) {
  const Case c;
  auto sk = c.Embed(true, true);
  ASSERT_TRUE(sk.ok());
  ASSERT_EQ(sk->point_labels.size(), c.cloud.size() / 3);
  std::vector<std::uint32_t> want(c.cloud.size() / 3, Skeleton::kNoNode);
  auto label = [&](const std::vector<std::uint32_t>& samples, std::uint32_t node) {
    for (std::uint32_t s : samples) {
      for (std::uint32_t k = c.points.first[s]; k < c.points.first[s + 1]; ++k) want[k] = node;
    }
  };
  label(c.ma, 0);
  label(c.mb, 1);
  label(c.mc, 2);
  label(c.md, 2);  // absorbed by C
  EXPECT_EQ(sk->point_labels, want);
  // Weights sum to the labelled points; the stray sample's points have none.
  double total = 0;
  for (const SkeletonNode& n : sk->nodes) total += n.weight;
  const std::size_t stray_points = c.points.first[c.stray + 1] - c.points.first[c.stray];
  EXPECT_EQ(total, double(c.cloud.size() / 3 - stray_points));
  EXPECT_EQ(std::count(sk->point_labels.begin(), sk->point_labels.end(), Skeleton::kNoNode),
            std::ptrdiff_t(stray_points));
  // Labels do not change the skeleton.
  auto plain = c.Embed(true, false);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->edges, sk->edges);
  ASSERT_EQ(plain->nodes.size(), sk->nodes.size());
}

TEST(EmbedReebGraph, OnAScanWeightsCountTheLabelledPoints) {
  synthetic::ScanOptions so;
  so.points = 30000;
  so.outliers = 0.01;
  so.seed = 7;
  const Cloud cloud = synthetic::GenerateScan(synthetic::Shape::kY, so).xyz;
  SamplingOptions sampling;
  sampling.max_working_points = 5000;  // samples of several points each
  const testing_util::Stages s = testing_util::Prepare(cloud, sampling);
  auto reeb = BuildReebGraph(s.points, s.graph, ReebGraphOptions{}, nullptr);
  ASSERT_TRUE(reeb.ok());
  ASSERT_TRUE(PruneSpurs(s.points, SpurOptions{}, &*reeb, nullptr).ok());
  auto sk = EmbedReebGraph(View(cloud), s.tree, s.points, s.graph, *reeb, EmbeddingOptions{}, true, nullptr);
  ASSERT_TRUE(sk.ok());
  std::vector<double> count(sk->nodes.size(), 0);
  for (std::uint32_t l : sk->point_labels) {
    if (l != Skeleton::kNoNode) count[l] += 1;
  }
  for (std::size_t v = 0; v < sk->nodes.size(); ++v) EXPECT_EQ(count[v], sk->nodes[v].weight) << "node " << v;
  // Every point of a sample gets the sample's label.
  for (std::uint32_t smp = 0; smp < s.points.size(); ++smp) {
    const std::uint32_t l = sk->point_labels[s.tree.sorted_points[s.points.first[smp]]];
    for (std::uint32_t k = s.points.first[smp]; k < s.points.first[smp + 1]; ++k) {
      ASSERT_EQ(sk->point_labels[s.tree.sorted_points[k]], l) << "sample " << smp;
    }
  }
}

// A surface sampled at the given points, one input point per sample, and its
// neighbour graph.
struct SampledSurface {
  Cloud cloud;
  Octree order;
  WorkingPoints points;
  NeighborGraph graph;

  void Sample(const std::vector<Vec3>& pos) {
    points = testing_util::HandPoints(pos);
    for (const Vec3& p : pos) {
      for (double x : p) cloud.push_back(static_cast<float>(x));
    }
    order = testing_util::IdentityOrder(pos.size());
    auto g = BuildNeighborGraph(points, NeighborGraphOptions{}, nullptr);
    EXPECT_TRUE(g.ok());
    graph = *std::move(g);
  }
};

// An L of two capsules (radii radius_x and radius_y, 1 unless given; axes
// from (start_x, 0, 0), the origin unless given, to (6, 0, 0) and from the
// origin to (0, 6, 0)), its closed surface sampled
// on a jittered grid about 0.1 apart, or only the part facing a scanner on +z
// (normal z >= -0.2). Three Reeb nodes: the arms (x > 2, y > 2), joined
// by one edge, and the corner between them: the straight chord between the
// arms' nodes crosses the air inside the corner.
struct ElbowCase : SampledSurface {
  ReebGraph reeb;
  std::array<double, 2> radius;
  std::array<double, 2> start;  // of each axis

  // Distance from the nearest arm's axis in that arm's radii: above 1 is
  // outside the L.
  double AxisDistance(const Vec3& p) const {
    auto to_segment = [&](int axis) {
      Vec3 q{0, 0, 0};
      q[axis] = std::clamp(p[axis], start[axis], 6.0);
      return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) / radius[axis];
    };
    return std::min(to_segment(0), to_segment(1));
  }

  explicit ElbowCase(bool one_sided, double radius_x = 1, double radius_y = 1, double start_x = 0)
      : radius{radius_x, radius_y}, start{start_x, 0} {
    std::vector<Vec3> pos;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.02, 0.02);
    // Points on each capsule's surface: rings along the axis and two caps,
    // kept when outside the other capsule.
    for (int axis = 0; axis < 2; ++axis) {
      const int u = 1 - axis, v = 2;
      const double rad = radius[axis];
      const int first = static_cast<int>(std::round(10 * (start[axis] - rad)));
      const int last = static_cast<int>(std::round(10 * (6 + rad)));
      for (int i = first; i <= last; ++i) {
        const double t = 0.1 * i;  // along the axis; beyond [start, 6]: the caps
        const double along = std::clamp(t, start[axis], 6.0);
        const double cap = t < start[axis] ? start[axis] - t : t > 6 ? t - 6 : 0;
        const double r = std::sqrt(std::max(0.0, rad * rad - cap * cap));
        const int count = std::max(1, int(std::round(63 * r)));
        for (int k = 0; k < count; ++k) {
          const double phi = 2 * std::numbers::pi * (k + 0.5 * (i & 1)) / count;
          Vec3 p{0, 0, 0};
          p[axis] = t;
          p[u] = r * std::cos(phi) + jitter(rng);
          p[v] = r * std::sin(phi) + jitter(rng);
          Vec3 q{0, 0, 0};  // the other capsule's nearest axis point
          q[1 - axis] = std::clamp(p[1 - axis], start[1 - axis], 6.0);
          if (std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < radius[1 - axis] - 1e-9) continue;
          Vec3 centre{0, 0, 0};
          centre[axis] = along;
          const Vec3 n{p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]};
          if (one_sided && n[2] < -0.2 * std::hypot(n[0], n[1], n[2])) continue;
          pos.push_back(p);
        }
      }
    }
    Sample(pos);
    std::vector<std::uint32_t> arm_x, arm_y, corner;
    for (std::uint32_t s = 0; s < pos.size(); ++s) {
      (pos[s][0] > 2 ? arm_x : pos[s][1] > 2 ? arm_y : corner).push_back(s);
    }
    const std::uint32_t x = reeb.AddNode(arm_x, 0);
    const std::uint32_t y = reeb.AddNode(arm_y, 1);
    reeb.AddNode(corner, 2);
    reeb.AddEdge(x, y);
  }

  // The largest AxisDistance along the skeleton's edges. `sides`: passed to
  // EmbedReebGraph.
  double WorstEdgeDistance(bool bend, SurfaceSides* sides = nullptr) const {
    EmbeddingOptions o;
    o.boundary_nodes = false;  // the chord itself
    o.bend_edges = bend;
    auto sk = EmbedReebGraph(View(cloud), order, points, graph, reeb, o, false, nullptr, sides);
    EXPECT_TRUE(sk.ok()) << sk.status();
    if (!sk.ok()) return 1e9;
    double worst = 0;
    for (const auto& [a, b] : sk->edges) {
      const Vec3 p = sk->nodes[a].position, q = sk->nodes[b].position;
      for (int t = 0; t <= 50; ++t) {
        const Vec3 x{p[0] + (q[0] - p[0]) * t / 50, p[1] + (q[1] - p[1]) * t / 50, p[2] + (q[2] - p[2]) * t / 50};
        worst = std::max(worst, AxisDistance(x));
      }
    }
    return worst;
  }
};

TEST(EmbedReebGraph, EdgesThatLeaveTheShapeAreBentThroughIt) {
  for (bool one_sided : {false, true}) {
    SCOPED_TRACE(one_sided ? "one-sided" : "closed");
    const ElbowCase c(one_sided);
    // Without bending, the chord leaves the capsules (radius 1) ...
    EXPECT_GT(c.WorstEdgeDistance(false), 1.2);
    // ... with it, the path stays inside.
    EXPECT_LT(c.WorstEdgeDistance(true), 1.0);
  }
}

// A thick arm (radius 2, its axis from x = 1.5) and a thin one (0.5) entering
// its rounded end: the deepest points near the chord's middle lie on the
// thick arm's axis, and the half from there to the thin arm's node still
// crosses the air, as does every later half through the thick arm's deepest
// points (a camel's chest beside its front leg). The bend goes through a
// point from which both halves stay inside, near the corner.
TEST(EmbedReebGraph, BendsGoThroughAPointFromWhichBothHalvesStayInside) {
  const ElbowCase c(false, 2.0, 0.5, 1.5);
  EXPECT_GT(c.WorstEdgeDistance(false), 1.5);
  EXPECT_LT(c.WorstEdgeDistance(true), 1.0);
}

TEST(EmbedReebGraph, TakesTheInwardNormalsItIsGiven) {
  const ElbowCase c(false);
  const double own = c.WorstEdgeDistance(true);
  ASSERT_LT(own, 1.0);
  // The normals it computes itself (SimplifyLoops hands them over), or
  // sides with nothing computed yet (computed here, and kept there): the
  // same skeleton.
  const std::vector<Vec3> inward = InwardNormals(c.points, c.graph, c.reeb);
  SurfaceSides given(c.points, c.graph, inward);
  EXPECT_EQ(c.WorstEdgeDistance(true, &given), own);
  SurfaceSides none(c.points, c.graph);
  EXPECT_EQ(c.WorstEdgeDistance(true, &none), own);
  EXPECT_TRUE(none.has_inward());
  // Normals turned outwards: nothing is inside, so the chord is not bent.
  std::vector<Vec3> outward = inward;
  for (Vec3& n : outward) n = {-n[0], -n[1], -n[2]};
  SurfaceSides outwards(c.points, c.graph, outward);
  EXPECT_GT(c.WorstEdgeDistance(true, &outwards), 1.2);
}

// A tube of radius 1 along x, from a flat end (a disc at x = 0) to a
// rounded one (a half sphere from x = 6 to its apex at x = 7), sampled about
// 0.1 apart; one Reeb node per slab 0.25 wide, in a path.
struct FlatEndCase : SampledSurface {
  ReebGraph reeb;
  std::vector<Vec3> pos;

  // folded: the path starts at the third slab (x 0.5 .. 0.75) and goes back
  // to the first two before it runs on from the fourth, as the oblique first
  // slabs at a broad end do, whose medial points lie up the limb.
  explicit FlatEndCase(bool folded = false) {
    for (int i = 1; i <= 9; ++i) {  // the disc
      for (const Vec3& p : testing_util::RingSamples({0, 0, 0}, 0.1 * i, 7 * i, 0, 0.3 * i)) pos.push_back(p);
    }
    pos.push_back({0, 0, 0});
    for (int i = 0; i <= 60; ++i) {  // the tube
      for (const Vec3& p : testing_util::RingSamples({0.1 * i, 0, 0}, 1, 63, 0, 0.05 * (i & 1))) pos.push_back(p);
    }
    for (int i = 1; i <= 9; ++i) {  // the half sphere
      const double r = std::sqrt(1 - 0.01 * i * i);
      const int count = std::max(6, int(std::round(63 * r)));
      for (const Vec3& p : testing_util::RingSamples({6 + 0.1 * i, 0, 0}, r, count, 0)) pos.push_back(p);
    }
    pos.push_back({7, 0, 0});
    Sample(pos);
    std::vector<std::vector<std::uint32_t>> slab(28);
    for (std::uint32_t s = 0; s < pos.size(); ++s) {
      slab[std::min<std::size_t>(27, static_cast<std::size_t>(pos[s][0] / 0.25 + 1e-9))].push_back(s);
    }
    std::vector<std::size_t> path(slab.size());
    for (std::size_t k = 0; k < path.size(); ++k) path[k] = k;
    if (folded) std::rotate(path.begin(), path.begin() + 2, path.begin() + 3);  // 2, 0, 1, 3, ...
    std::uint32_t prev = ReebGraph::kNone;
    for (std::size_t k = 0; k < path.size(); ++k) {
      const std::uint32_t v = reeb.AddNode(slab[path[k]], static_cast<std::int64_t>(k));
      if (prev != ReebGraph::kNone) reeb.AddEdge(prev, v);
      prev = v;
    }
  }

  // trim: both tip trims; trim_folds, when given, the fold trim alone.
  absl::StatusOr<Skeleton> Embed(bool trim, std::vector<std::uint32_t>* node_of_reeb = nullptr,
                                 std::optional<bool> trim_folds = std::nullopt) const {
    EmbeddingOptions o;
    o.trim_capped_tips = trim;
    o.trim_folded_tips = trim_folds.value_or(trim);
    return EmbedReebGraph(View(cloud), order, points, graph, reeb, o, true, nullptr, nullptr, node_of_reeb);
  }

  // The distance from p to the nearest sample.
  double Depth(const Vec3& p) const {
    double best = 1e300;
    for (const Vec3& q : pos) best = std::min(best, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
    return best;
  }
};

// The skeleton's two ends, lowest x first.
std::array<Vec3, 2> Ends(const Skeleton& sk) {
  std::vector<int> degree(sk.nodes.size(), 0);
  for (const auto& [a, b] : sk.edges) {
    ++degree[a];
    ++degree[b];
  }
  std::vector<Vec3> ends;
  for (std::size_t v = 0; v < sk.nodes.size(); ++v) {
    if (degree[v] == 1) ends.push_back(sk.nodes[v].position);
  }
  EXPECT_EQ(ends.size(), 2u);
  if (ends.size() != 2) return {};
  if (ends[0][0] > ends[1][0]) std::swap(ends[0], ends[1]);
  return {ends[0], ends[1]};
}

TEST(EmbedReebGraph, BranchesEndInsideTheirLimbNotOnItsFlatEnd) {
  const FlatEndCase c;
  auto untrimmed = c.Embed(false);
  ASSERT_TRUE(untrimmed.ok()) << untrimmed.status();
  // Without the trim, the flat end's first piece (the disc and the first
  // rings) leaves its node a fifth of a radius from the surface.
  EXPECT_LT(c.Depth(Ends(*untrimmed)[0]), 0.2);
  auto sk = c.Embed(true);
  ASSERT_TRUE(sk.ok()) << sk.status();
  const std::array<Vec3, 2> ends = Ends(*sk);
  // Both ends are at least a third of the radius inside, and within about
  // one radius of the tube's ends (0 and 7).
  EXPECT_GE(c.Depth(ends[0]), 0.35);
  EXPECT_LE(ends[0][0], 1.0);
  EXPECT_GE(c.Depth(ends[1]), 0.35);
  EXPECT_GE(ends[1][0], 6.0);
  // The trimmed nodes' points belong to the nodes that stay: every point is
  // labelled with a node, and the weights add up to the points.
  double weight = 0;
  for (const SkeletonNode& n : sk->nodes) weight += n.weight;
  EXPECT_EQ(weight, static_cast<double>(c.pos.size()));
  for (std::uint32_t l : sk->point_labels) EXPECT_LT(l, sk->nodes.size());
  EXPECT_LT(sk->nodes.size(), untrimmed->nodes.size());
}

// The x of each node along a path skeleton, from its end of lower x.
std::vector<double> XAlongPath(const Skeleton& sk) {
  std::vector<std::vector<std::uint32_t>> adj(sk.nodes.size());
  for (const auto& [a, b] : sk.edges) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  std::uint32_t start = Skeleton::kNoNode;
  for (std::uint32_t v = 0; v < sk.nodes.size(); ++v) {
    if (adj[v].size() == 1 && (start == Skeleton::kNoNode || sk.nodes[v].position[0] < sk.nodes[start].position[0])) {
      start = v;
    }
  }
  std::vector<double> xs;
  for (std::uint32_t prev = Skeleton::kNoNode, v = start; v != Skeleton::kNoNode;) {
    xs.push_back(sk.nodes[v].position[0]);
    std::uint32_t next = Skeleton::kNoNode;
    for (std::uint32_t u : adj[v]) {
      if (u != prev) next = u;
    }
    prev = v;
    v = next;
    if (xs.size() > sk.nodes.size()) break;  // not a path
  }
  return xs;
}

// The largest step back (towards lower x) along the path.
double LargestStepBack(const std::vector<double>& xs) {
  double back = 0;
  for (std::size_t k = 1; k < xs.size(); ++k) back = std::max(back, xs[k - 1] - xs[k]);
  return back;
}

TEST(EmbedReebGraph, BranchesDoNotFoldBackAtTheirTips) {
  const FlatEndCase c(true);
  auto folded = c.Embed(true, nullptr, false);
  ASSERT_TRUE(folded.ok()) << folded.status();
  // Without the fold trim the path starts at the third slab's node and runs
  // back to the flat end before it goes on along the tube.
  const std::vector<double> before = XAlongPath(*folded);
  ASSERT_EQ(before.size(), folded->nodes.size());
  EXPECT_GT(LargestStepBack(before), 0.2);
  auto sk = c.Embed(true);
  ASSERT_TRUE(sk.ok()) << sk.status();
  const std::vector<double> after = XAlongPath(*sk);
  ASSERT_EQ(after.size(), sk->nodes.size());
  // With it the path goes one way along the tube.
  EXPECT_LT(LargestStepBack(after), 0.05);
  // Only the fold goes: the path still starts in the first slabs, at the
  // flat end (the capped trim ran before the fold trim, on the third slab's
  // ring, and does not run again), and reaches the rounded end.
  const std::array<Vec3, 2> ends = Ends(*sk);
  EXPECT_LE(ends[0][0], 0.5);
  EXPECT_GE(ends[1][0], 6.0);
  double weight = 0;
  for (const SkeletonNode& n : sk->nodes) weight += n.weight;
  EXPECT_EQ(weight, static_cast<double>(c.pos.size()));
  for (std::uint32_t l : sk->point_labels) EXPECT_LT(l, sk->nodes.size());
  // A path in the order of its slabs has no fold, so nothing more is trimmed
  // than the capped tips.
  const FlatEndCase straight;
  auto capped_only = straight.Embed(true, nullptr, false);
  auto both = straight.Embed(true);
  ASSERT_TRUE(capped_only.ok() && both.ok());
  EXPECT_EQ(both->nodes.size(), capped_only->nodes.size());
}

TEST(EmbedReebGraph, MapsEachReebNodeToTheSkeletonNodeHoldingItsSamples) {
  // With the flat end's trimmed nodes too: they map to the node inwards
  // that took their samples, as their points' labels say.
  const FlatEndCase c;
  std::vector<std::uint32_t> node_of_reeb;
  auto sk = c.Embed(true, &node_of_reeb);
  ASSERT_TRUE(sk.ok()) << sk.status();
  ASSERT_EQ(node_of_reeb.size(), c.reeb.capacity());
  std::set<std::uint32_t> used;
  for (std::uint32_t v : c.reeb.Nodes()) {
    ASSERT_LT(node_of_reeb[v], sk->nodes.size()) << "Reeb node " << v;
    used.insert(node_of_reeb[v]);
    for (std::uint32_t s : c.reeb.members(v)) {
      for (std::uint32_t k = c.points.first[s]; k < c.points.first[s + 1]; ++k) {
        EXPECT_EQ(sk->point_labels[c.order.sorted_points[k]], node_of_reeb[v]) << "Reeb node " << v;
      }
    }
  }
  // Fewer skeleton nodes than Reeb nodes are used: the trimmed ones share.
  EXPECT_LT(used.size(), c.reeb.Nodes().size());
}

TEST(EmbedReducedGraph, NodesAreTheReducedMomentsAndLabelsFollowTheLeaves) {
  synthetic::ScanOptions so;
  so.points = 8000;
  so.seed = 8;
  const Cloud cloud = synthetic::GenerateScan(synthetic::Shape::kY, so).xyz;
  auto tree = BuildOctree(View(cloud), OctreeOptions{30, 20}, nullptr);
  ASSERT_TRUE(tree.ok());
  auto graph = BuildOctreeGraph(*tree, View(cloud), GraphOptions{}, nullptr);
  ASSERT_TRUE(graph.ok());
  auto reduced = ReduceGraph(*graph, ReductionOptions{}, nullptr);
  ASSERT_TRUE(reduced.ok());
  auto sk = EmbedReducedGraph(View(cloud), *tree, *reduced, true, nullptr);
  ASSERT_TRUE(sk.ok());
  ASSERT_EQ(sk->nodes.size(), reduced->moments.size());
  for (std::size_t v = 0; v < sk->nodes.size(); ++v) {
    EXPECT_EQ(sk->nodes[v].position, reduced->moments[v].mean);
    EXPECT_EQ(sk->nodes[v].weight, reduced->moments[v].count);
    EXPECT_EQ(sk->nodes[v].radius, reduced->moments[v].SpreadAcross());
  }
  EXPECT_EQ(sk->edges, reduced->edges);
  for (std::size_t li = 0; li < tree->leaves.size(); ++li) {
    for (std::uint32_t k = tree->leaves[li].begin; k < tree->leaves[li].end; ++k) {
      ASSERT_EQ(sk->point_labels[tree->sorted_points[k]], reduced->vertex_of_input[li]);
    }
  }
  auto unlabelled = EmbedReducedGraph(View(cloud), *tree, *reduced, false, nullptr);
  ASSERT_TRUE(unlabelled.ok());
  EXPECT_TRUE(unlabelled->point_labels.empty());
}

TEST(Embedding, Cancelled) {
  const Case c;
  RunControl control;
  control.Cancel();
  EXPECT_EQ(EmbedReebGraph(View(c.cloud), c.order, c.points, c.graph, c.reeb, EmbeddingOptions{}, true,
                           &control)
                .status()
                .code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ogskel
