// The clean-up passes (reeb_cleanup.h), each on a tiny hand-built Reeb graph
// over a hand-made sample set (tubes sampled ring by ring): a spur pruned and a
// long branch kept; a small loop across a sampling gap merged and a wide
// tunnel kept, and cut where a branch is less than half a ring; a tunnel
// inside one slab piece revealed; two touching tubes (an X) split, also where
// they bend; two components bridged across a small gap and not across a
// large one.
#include "ogskel/core/reeb_cleanup.h"

#include <algorithm>
#include <set>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "stage_util.h"
#include "surface_sides.h"

namespace ogskel {
namespace {

using testing_util::Vec3;
constexpr double kPi = std::numbers::pi;

// Samples and, per sample, a tag (which tube, which part) for the tests.
struct Samples {
  std::vector<Vec3> pos;
  std::vector<int> tag;
  std::vector<std::uint32_t> Where(const std::function<bool(std::uint32_t)>& pred) const {
    std::vector<std::uint32_t> out;
    for (std::uint32_t i = 0; i < pos.size(); ++i) {
      if (pred(i)) out.push_back(i);
    }
    return out;
  }
};

// A tube of radius 1 around the axis p(x) = base + x * dir (dir need not be
// unit; x is the axis parameter), rings every 0.1 in x, 63 samples a ring
// (0.1 apart), ring angles in `keep` only. `jitter` moves each sample by up
// to that fraction of the spacing along the axis and around it (a fixed
// seed): a scan's samples are not on a grid, and the area the winding number
// gives a sample (from its 8th neighbour) is too small on one.
void AddTube(Samples& s, int tag, const Vec3& base, const Vec3& dir, double x0, double x1,
             const std::function<bool(double x, double angle)>& keep = nullptr, double jitter = 0) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> offset(-0.5 * jitter, 0.5 * jitter);
  const double len = std::hypot(dir[0], dir[1], dir[2]);
  const Vec3 a{dir[0] / len, dir[1] / len, dir[2] / len};
  const Vec3 helper = std::abs(a[2]) < 0.9 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
  Vec3 e1{a[1] * helper[2] - a[2] * helper[1], a[2] * helper[0] - a[0] * helper[2],
          a[0] * helper[1] - a[1] * helper[0]};
  const double n1 = std::hypot(e1[0], e1[1], e1[2]);
  for (double& v : e1) v /= n1;
  const Vec3 e2{a[1] * e1[2] - a[2] * e1[1], a[2] * e1[0] - a[0] * e1[2], a[0] * e1[1] - a[1] * e1[0]};
  for (int i = 0; x0 + 0.1 * i < x1 - 1e-9; ++i) {
    const double x = x0 + 0.1 * i;
    for (int k = 0; k < 63; ++k) {
      const double t = 2 * kPi * k / 63;
      if (keep && !keep(x, t)) continue;
      const double xj = x + 0.1 * offset(rng), tj = t + 2 * kPi / 63 * offset(rng);
      Vec3 p;
      for (int c = 0; c < 3; ++c) {
        p[c] = base[c] + xj * dir[c] + std::cos(tj) * e1[c] + std::sin(tj) * e2[c];
      }
      s.pos.push_back(p);
      s.tag.push_back(tag);
    }
  }
}

// A hand-built Reeb graph over samples: nodes by (level, predicate), edges by
// hand.
struct Hand {
  Samples samples;
  WorkingPoints points;
  NeighborGraph graph;
  ReebGraph reeb;

  void Finish() {
    points = testing_util::HandPoints(samples.pos);
    auto g = BuildNeighborGraph(points, NeighborGraphOptions{}, nullptr);
    EXPECT_TRUE(g.ok()) << g.status();
    if (g.ok()) graph = *std::move(g);
  }
  // The Reeb graph's geodesic distances for shapes along x from x = 0: each
  // sample's x (RevealHiddenLoops reads them).
  void DistanceAlongX() {
    reeb.distance.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) reeb.distance[i] = points.position[i][0];
  }
  std::uint32_t Node(std::int64_t level, const std::function<bool(std::uint32_t)>& pred) {
    const std::vector<std::uint32_t> m = samples.Where(pred);
    EXPECT_FALSE(m.empty()) << "empty node at level " << level;
    return reeb.AddNode(m, level);
  }
};

std::size_t Components(const ReebGraph& r) {
  const std::vector<std::uint32_t> nodes = r.Nodes();
  std::size_t edges = 0;
  for (std::uint32_t v : nodes) edges += r.neighbors(v).size();
  return testing_util::Betti1(r) + nodes.size() - edges / 2;
}

// ---- PruneSpurs ------------------------------------------------------------------

// A path P0 .. P10 of unit rings along x (levels 0 .. 10, slab 1), a junction
// at P5, a one-slab spur S beside it and a five-slab branch B1 .. B5 along y.
struct SpurCase {
  ReebGraph r;
  WorkingPoints points;
  std::vector<std::uint32_t> path, branch;
  std::uint32_t spur = 0;
  SpurCase() {
    std::vector<Vec3> pos;
    std::vector<std::vector<std::uint32_t>> members;
    auto ring = [&](const Vec3& c, double radius, int axis) {
      std::vector<std::uint32_t> m;
      for (const Vec3& p : testing_util::RingSamples(c, radius, 16, axis)) {
        m.push_back(static_cast<std::uint32_t>(pos.size()));
        pos.push_back(p);
      }
      members.push_back(m);
      return members.size() - 1;
    };
    std::vector<std::size_t> p_ring, b_ring;
    for (int i = 0; i <= 10; ++i) p_ring.push_back(ring({double(i), 0, 0}, 1, 0));
    // The spur stands out of the junction (radius 1) by half its own radius:
    // a bump, not a limb.
    const std::size_t s_ring = ring({5, 1.15, 0}, 0.3, 1);
    for (int i = 1; i <= 5; ++i) b_ring.push_back(ring({5, 1.5 + i, 0}, 0.5, 1));
    points = testing_util::HandPoints(pos);
    r.slab = 1;
    for (int i = 0; i <= 10; ++i) path.push_back(r.AddNode(members[p_ring[i]], i));
    spur = r.AddNode(members[s_ring], 6);
    for (int i = 0; i < 5; ++i) branch.push_back(r.AddNode(members[b_ring[i]], 6 + i));
    for (int i = 0; i < 10; ++i) r.AddEdge(path[i], path[i + 1]);
    r.AddEdge(path[5], spur);
    r.AddEdge(path[5], branch[0]);
    for (int i = 0; i < 4; ++i) r.AddEdge(branch[i], branch[i + 1]);
  }
};

// The Reeb-level tests alone: the spur below would otherwise be deferred (a
// cross-section of 16 samples, its junction's spread over twice its own).
SpurOptions NoDeferral() {
  SpurOptions o;
  o.defer_thin_limbs = false;
  return o;
}

TEST(PruneSpurs, ShortSpurPrunedLongBranchKept) {
  SpurCase c;
  const std::vector<std::uint32_t> spur_members = c.r.members(c.spur);
  ASSERT_TRUE(PruneSpurs(c.points, NoDeferral(), &c.r, nullptr).ok());
  EXPECT_FALSE(c.r.alive(c.spur));
  // Its samples are labelled with the junction.
  EXPECT_EQ(c.r.absorbed(c.path[5]), spur_members);
  for (std::uint32_t v : c.path) EXPECT_TRUE(c.r.alive(v)) << "path node " << v;
  for (std::uint32_t v : c.branch) EXPECT_TRUE(c.r.alive(v)) << "branch node " << v;
  EXPECT_EQ(c.r.neighbors(c.path[5]).size(), 3u);
  EXPECT_EQ(c.r.Nodes().size(), 16u);
}

TEST(PruneSpurs, ABranchEndingInsideTheJunctionIsPruned) {
  // Three slabs long, but its tip lies within the junction's radius (1): a
  // bump, not a limb (min_reach).
  SpurCase c;
  c.r.Remove(c.spur, ReebGraph::kNone);
  for (std::uint32_t v : c.branch) c.r.Remove(v, ReebGraph::kNone);
  std::vector<Vec3> pos = c.points.position;
  std::vector<std::uint32_t> bump;
  for (int i = 0; i < 3; ++i) {
    std::vector<std::uint32_t> m;
    for (const Vec3& p : testing_util::RingSamples({5, 0.3 + 0.2 * i, 0}, 0.2, 8, 1)) {
      m.push_back(static_cast<std::uint32_t>(pos.size()));
      pos.push_back(p);
    }
    bump.push_back(c.r.AddNode(m, 6 + i));
  }
  c.points = testing_util::HandPoints(pos);
  c.r.AddEdge(c.path[5], bump[0]);
  c.r.AddEdge(bump[0], bump[1]);
  c.r.AddEdge(bump[1], bump[2]);
  // With min_reach 0 only the length counts, and three slabs are enough.
  SpurOptions length_only;
  length_only.min_reach = 0;
  ReebGraph copy = c.r;
  ASSERT_TRUE(PruneSpurs(c.points, length_only, &copy, nullptr).ok());
  for (std::uint32_t v : bump) EXPECT_TRUE(copy.alive(v));
  ASSERT_TRUE(PruneSpurs(c.points, SpurOptions{}, &c.r, nullptr).ok());
  for (std::uint32_t v : bump) EXPECT_FALSE(c.r.alive(v));
  EXPECT_EQ(c.r.absorbed(c.path[5]).size(), 24u);
  EXPECT_EQ(c.r.Nodes().size(), 11u);
}

TEST(PruneSpurs, AOneSlabBranchStandingOutByMoreThanItsRadiusIsALimb) {
  // The spur's tip (a ring of radius 0.3) moved out along y: one slab, but
  // at 2.5 it stands 1.5 beyond the junction's radius (1), and at 1.45 it
  // stands 0.45 beyond, more than its own radius though less than its width,
  // as a short thick limb does (a thumb, a sparse scan's arm, a twig). At
  // 1.2 it stands out by less than its radius, and with fewer samples than
  // a cross-section needs (8) it is a noise bump's tip: both are pruned.
  struct Tip {
    double y;
    int count;
    bool kept;
  };
  for (const Tip& t : {Tip{2.5, 16, true}, Tip{1.45, 16, true}, Tip{1.2, 16, false}, Tip{2.5, 8, false}}) {
    SCOPED_TRACE("tip at " + std::to_string(t.y) + ", " + std::to_string(t.count) + " samples");
    SpurCase c;
    c.r.Remove(c.spur, ReebGraph::kNone);
    for (std::uint32_t v : c.branch) c.r.Remove(v, ReebGraph::kNone);
    std::vector<Vec3> pos = c.points.position;
    std::vector<std::uint32_t> m;
    for (const Vec3& p : testing_util::RingSamples({5, t.y, 0}, 0.3, t.count, 1)) {
      m.push_back(static_cast<std::uint32_t>(pos.size()));
      pos.push_back(p);
    }
    c.points = testing_util::HandPoints(pos);
    const std::uint32_t tip = c.r.AddNode(m, 6);
    c.r.AddEdge(c.path[5], tip);
    ASSERT_TRUE(PruneSpurs(c.points, NoDeferral(), &c.r, nullptr).ok());
    EXPECT_EQ(c.r.alive(tip), t.kept);
    EXPECT_EQ(c.r.neighbors(c.path[5]).size(), t.kept ? 3u : 2u);
  }
}

TEST(PruneSpurs, AThinLimbOffAThickJunctionIsDeferredNotPruned) {
  // The spur of SpurCase fails the Reeb-level tests, but its tip is a
  // cross-section (16 samples) and the junction's spread (1) is over twice
  // its own (0.3): it comes back as a node of its own, on the junction, listed
  // for the skeleton-level test, and its samples are no longer the junction's.
  SpurCase c;
  const std::vector<std::uint32_t> spur_members = c.r.members(c.spur);
  ASSERT_TRUE(PruneSpurs(c.points, SpurOptions{}, &c.r, nullptr).ok());
  ASSERT_EQ(c.r.deferred_tips.size(), 1u);
  const std::uint32_t tip = c.r.deferred_tips[0];
  EXPECT_TRUE(c.r.alive(tip));
  EXPECT_EQ(c.r.members(tip), spur_members);
  EXPECT_EQ(c.r.level(tip), 6);
  EXPECT_EQ(c.r.neighbors(tip), std::vector<std::uint32_t>{c.path[5]});
  EXPECT_TRUE(c.r.absorbed(c.path[5]).empty());
  EXPECT_EQ(c.r.Nodes().size(), 17u);
  // Without the skeleton-level test (min_reach 0) nothing is deferred: the
  // one-slab spur goes by its length.
  SpurCase length_only;
  SpurOptions o;
  o.min_reach = 0;
  ASSERT_TRUE(PruneSpurs(length_only.points, o, &length_only.r, nullptr).ok());
  EXPECT_FALSE(length_only.r.alive(length_only.spur));
  EXPECT_TRUE(length_only.r.deferred_tips.empty());
}

TEST(PruneSpurs, ScrapsForksAndTheSourcesCapAreNotDeferred) {
  // The same spur with 8 samples (a scrap), with a radius of 0.6 (the
  // junction's spread is less than twice it: a fork), or at level 0 (the
  // first piece of the level sets, a cap around the geodesic source) is
  // pruned. At level 0 it spans 5 slabs, so its tip is moved to y = 0.9,
  // inside the junction's radius, to fail the reach test instead.
  struct Tip {
    int count;
    double radius, y;
    std::int64_t level;
  };
  for (const Tip& t : {Tip{8, 0.3, 1.15, 6}, Tip{16, 0.6, 1.15, 6}, Tip{16, 0.3, 0.9, 0}}) {
    SCOPED_TRACE(std::to_string(t.count) + " samples, radius " + std::to_string(t.radius) + ", level " +
                 std::to_string(t.level));
    SpurCase c;
    c.r.Remove(c.spur, ReebGraph::kNone);
    std::vector<Vec3> pos = c.points.position;
    std::vector<std::uint32_t> m;
    for (const Vec3& p : testing_util::RingSamples({5, t.y, 0}, t.radius, t.count, 1)) {
      m.push_back(static_cast<std::uint32_t>(pos.size()));
      pos.push_back(p);
    }
    c.points = testing_util::HandPoints(pos);
    const std::uint32_t tip = c.r.AddNode(m, t.level);
    c.r.AddEdge(c.path[5], tip);
    ASSERT_TRUE(PruneSpurs(c.points, SpurOptions{}, &c.r, nullptr).ok());
    EXPECT_FALSE(c.r.alive(tip));
    EXPECT_TRUE(c.r.deferred_tips.empty());
    EXPECT_EQ(c.r.absorbed(c.path[5]), m);
  }
}

TEST(PruneSpurs, ADeferredBranchCountsAsRemovedForTheOtherDecisions) {
  // At the path's node P5 a side piece X (level 6) forks into two one-slab
  // tips at level 7: A (16 samples, deferrable) and B (8, a scrap). A goes
  // first (same length, lower id) and takes X for this round. Pruned, it
  // leaves X of degree 2, and B then ends a two-slab branch from P5 reaching
  // 2 out of P5's radius 1: a limb, kept. Deferring A must not change that:
  // B stays, and A comes back on X.
  SpurCase c;
  c.r.Remove(c.spur, ReebGraph::kNone);
  for (std::uint32_t v : c.branch) c.r.Remove(v, ReebGraph::kNone);
  std::vector<Vec3> pos = c.points.position;
  auto ring = [&](const Vec3& centre, double radius, int count) {
    std::vector<std::uint32_t> m;
    for (const Vec3& p : testing_util::RingSamples(centre, radius, count, 1)) {
      m.push_back(static_cast<std::uint32_t>(pos.size()));
      pos.push_back(p);
    }
    return m;
  };
  const std::vector<std::uint32_t> x = ring({5, 1.5, 0}, 0.8, 16), a = ring({4.7, 2.0, 0}, 0.2, 16),
                                   b = ring({5.3, 2.0, 0}, 0.2, 8);
  c.points = testing_util::HandPoints(pos);
  const std::uint32_t vx = c.r.AddNode(x, 6), va = c.r.AddNode(a, 7), vb = c.r.AddNode(b, 7);
  c.r.AddEdge(c.path[5], vx);
  c.r.AddEdge(vx, va);
  c.r.AddEdge(vx, vb);
  ReebGraph plain = c.r;
  ASSERT_TRUE(PruneSpurs(c.points, NoDeferral(), &plain, nullptr).ok());
  EXPECT_FALSE(plain.alive(va));
  EXPECT_TRUE(plain.alive(vb));
  EXPECT_TRUE(plain.alive(vx));
  ASSERT_TRUE(PruneSpurs(c.points, SpurOptions{}, &c.r, nullptr).ok());
  EXPECT_TRUE(c.r.alive(vb));
  EXPECT_TRUE(c.r.alive(vx));
  ASSERT_EQ(c.r.deferred_tips.size(), 1u);
  EXPECT_EQ(c.r.members(c.r.deferred_tips[0]), a);
  EXPECT_EQ(c.r.neighbors(vx).size(), 3u);
}

TEST(PruneSpurs, APathHasNoSpursAndZeroOptionsPruneNothing) {
  SpurCase c;
  SpurOptions off;
  off.min_slabs = 0;
  off.min_reach = 0;
  ReebGraph copy = c.r;
  ASSERT_TRUE(PruneSpurs(c.points, off, &copy, nullptr).ok());
  EXPECT_EQ(copy.Nodes().size(), 17u);
  // Without the junction's side branches the path stays whole: its ends are
  // no branches.
  c.r.Remove(c.spur, ReebGraph::kNone);
  for (std::uint32_t v : c.branch) c.r.Remove(v, ReebGraph::kNone);
  ASSERT_TRUE(PruneSpurs(c.points, SpurOptions{}, &c.r, nullptr).ok());
  EXPECT_EQ(c.r.Nodes().size(), 11u);
}

TEST(PruneSpurs, Cancelled) {
  SpurCase c;
  RunControl control;
  control.Cancel();
  EXPECT_EQ(PruneSpurs(c.points, SpurOptions{}, &c.r, &control).code(), absl::StatusCode::kCancelled);
}

// ---- BridgeGaps ------------------------------------------------------------------

// Chains of unit rings along x, one per [start, end) given, each its own
// component; median spacing 0.1.
struct BridgeCase {
  ReebGraph r;
  WorkingPoints points;
  NeighborGraph graph;
  std::vector<std::vector<std::uint32_t>> chains;
  explicit BridgeCase(const std::vector<std::pair<double, double>>& spans) {
    std::vector<Vec3> pos;
    std::vector<std::vector<std::vector<std::uint32_t>>> members;
    for (const auto& [x0, x1] : spans) {
      members.emplace_back();
      for (double x = x0; x <= x1 + 1e-9; x += 1) {
        std::vector<std::uint32_t> m;
        for (const Vec3& p : testing_util::RingSamples({x, 0, 0}, 1, 16, 0)) {
          m.push_back(static_cast<std::uint32_t>(pos.size()));
          pos.push_back(p);
        }
        members.back().push_back(m);
      }
    }
    points = testing_util::HandPoints(pos);
    graph.median_spacing = 0.1;
    r.slab = 0.3;
    for (std::size_t c = 0; c < members.size(); ++c) {
      chains.emplace_back();
      for (std::size_t i = 0; i < members[c].size(); ++i) {
        chains.back().push_back(r.AddNode(members[c][i], std::int64_t(i)));
        if (i > 0) r.AddEdge(chains.back()[i - 1], chains.back()[i]);
      }
    }
  }
  bool Joined(std::uint32_t a, std::uint32_t b) const {
    const auto& nb = r.neighbors(a);
    return std::binary_search(nb.begin(), nb.end(), b);
  }
};

TEST(BridgeGaps, SmallGapBridgedBetweenTheClosestNodes) {
  // Two chains 0 .. 5 and 5.5 .. 10.5: a gap of 0.5 (5 spacings, under 12).
  BridgeCase c({{0, 5}, {5.5, 10.5}});
  ASSERT_EQ(Components(c.r), 2u);
  ASSERT_TRUE(BridgeGaps(c.points, c.graph, BridgeOptions{}, &c.r, nullptr).ok());
  EXPECT_EQ(Components(c.r), 1u);
  EXPECT_TRUE(c.Joined(c.chains[0].back(), c.chains[1].front()));
  EXPECT_EQ(testing_util::Betti1(c.r), 0u);
}

TEST(BridgeGaps, LargeGapNotBridged) {
  // A gap of 5 between tubes of radius 1: 50 spacings (over 12) and 5 radii
  // (over 4).
  BridgeCase c({{0, 5}, {10, 15}});
  ASSERT_TRUE(BridgeGaps(c.points, c.graph, BridgeOptions{}, &c.r, nullptr).ok());
  EXPECT_EQ(Components(c.r), 2u);
  // A larger max_gap bridges it; both limits 0 disable the pass.
  BridgeOptions wide;
  wide.max_gap = 55;
  BridgeCase d({{0, 5}, {10, 15}});
  ASSERT_TRUE(BridgeGaps(d.points, d.graph, wide, &d.r, nullptr).ok());
  EXPECT_EQ(Components(d.r), 1u);
  BridgeOptions off;
  off.max_gap = 0;
  off.max_gap_radii = 0;
  BridgeCase e({{0, 5}, {5.5, 10.5}});
  ASSERT_TRUE(BridgeGaps(e.points, e.graph, off, &e.r, nullptr).ok());
  EXPECT_EQ(Components(e.r), 2u);
}

TEST(BridgeGaps, GapScaledByTheTubeRadius) {
  // A hole across a tube of radius 1 leaves a gap of 2: 20 spacings (over 12)
  // but 2 radii (under 4), so it is bridged; without the radius limit it is not.
  BridgeCase c({{0, 5}, {7, 12}});
  ASSERT_TRUE(BridgeGaps(c.points, c.graph, BridgeOptions{}, &c.r, nullptr).ok());
  EXPECT_EQ(Components(c.r), 1u);
  EXPECT_TRUE(c.Joined(c.chains[0].back(), c.chains[1].front()));
  BridgeOptions spacing_only;
  spacing_only.max_gap_radii = 0;
  BridgeCase d({{0, 5}, {7, 12}});
  ASSERT_TRUE(BridgeGaps(d.points, d.graph, spacing_only, &d.r, nullptr).ok());
  EXPECT_EQ(Components(d.r), 2u);
}

TEST(BridgeGaps, NearestFirstWithoutCycles) {
  // Three chains, gaps 0.3 and 0.6, and a fourth 5 away (5 radii): the first
  // three are joined in a row (a tree of bridges), the fourth stays apart.
  BridgeCase c({{0, 3}, {3.3, 6.3}, {6.9, 9.9}, {14.9, 17.9}});
  ASSERT_TRUE(BridgeGaps(c.points, c.graph, BridgeOptions{}, &c.r, nullptr).ok());
  EXPECT_EQ(Components(c.r), 2u);
  EXPECT_EQ(testing_util::Betti1(c.r), 0u);
  EXPECT_TRUE(c.Joined(c.chains[0].back(), c.chains[1].front()));
  EXPECT_TRUE(c.Joined(c.chains[1].back(), c.chains[2].front()));
  for (std::uint32_t v : c.chains[3]) {
    for (std::uint32_t u : c.r.neighbors(v)) {
      EXPECT_NE(std::find(c.chains[3].begin(), c.chains[3].end(), u), c.chains[3].end());
    }
  }
}

// ---- SimplifyLoops ---------------------------------------------------------------

// A tube along x (0 .. length), levels of 1 in x. Between x = 8 and 12,
// samples with angles in `gap` are missing: there the slabs are two pieces,
// upper (y > 0) and lower, and the Reeb graph has a loop.
struct SlitTube {
  Hand h;
  std::vector<std::uint32_t> upper, lower;
  explicit SlitTube(const std::function<bool(double angle)>& gap, int length = 20, double jitter = 0) {
    AddTube(h.samples, 0, {0, 0, 0}, {1, 0, 0}, 0, length,
            [&](double x, double t) { return x < 8 - 1e-9 || x > 12 - 1e-9 || !gap(t); }, jitter);
    h.Finish();
    h.reeb.slab = 1;
    std::vector<std::uint32_t> prev;
    for (int level = 0; level < length; ++level) {
      auto in_level = [&, level](std::uint32_t i) {
        const double x = h.samples.pos[i][0];
        return x >= level - 1e-9 && x < level + 1 - 1e-9;
      };
      std::vector<std::uint32_t> now;
      if (level >= 8 && level < 12) {
        now.push_back(h.Node(level, [&](std::uint32_t i) { return in_level(i) && h.samples.pos[i][2] > 0; }));
        now.push_back(h.Node(level, [&](std::uint32_t i) { return in_level(i) && h.samples.pos[i][2] < 0; }));
        upper.push_back(now[0]);
        lower.push_back(now[1]);
      } else {
        now.push_back(h.Node(level, in_level));
      }
      for (std::uint32_t a : prev) {
        for (std::uint32_t b : now) {
          // Pieces meet where they share a side (or one is whole).
          if (prev.size() == 1 || now.size() == 1 || (a == prev[0]) == (b == now[0])) h.reeb.AddEdge(a, b);
        }
      }
      prev = now;
    }
  }
};

// Missing strips: ring samples k (of 63, at angle 2 pi k / 63) within
// `half` samples of the planes z = 0 (AddTube's ring for an axis along x puts
// angle 0 at -y and pi at +y): at k = 62, 0 (t = 0) and k = 31, 32 (t = pi)
// for half = 1, and 2 * half samples on each side in general.
bool Slit(double t, int half) {
  const long k = std::lround(t * 63 / (2 * kPi));
  const bool at_zero = k < half || k >= 63 - half;                  // 63 - half .. 62, 0 .. half - 1
  const bool at_pi = k >= 32 - half && k < 32 + half;               // 32 - half .. 31 + half
  return at_zero || at_pi;
}

TEST(SimplifyLoops, SmallLoopAcrossASamplingGapIsMerged) {
  // Strips of 2 missing samples (a gap of 0.3, about 2.1 spacings: wider than
  // an edge reaches, narrower than loops.min_width = 2.5 spacings).
  SlitTube c([](double t) { return Slit(t, 1); });
  ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
  // The width rule alone merges it (inside_winding = 1: nothing is inside).
  LoopOptions width_only;
  width_only.inside_winding = 1;
  ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, width_only, &c.h.reeb, nullptr).ok());
  EXPECT_TRUE(c.h.reeb.FindLoops().empty());
  for (std::size_t i = 0; i < c.upper.size(); ++i) {
    EXPECT_NE(c.h.reeb.alive(c.upper[i]), c.h.reeb.alive(c.lower[i])) << "level " << 8 + i;
  }
  EXPECT_EQ(c.h.reeb.Nodes().size(), 20u);
}

TEST(SimplifyLoops, HoleInTheSurfaceIsMergedByItsWindingNumber) {
  // Strips of 14 missing samples (a gap of about 1.4: 10 spacings): too wide
  // for the width rule, but the segment between the two pieces runs inside
  // the tube.
  {
    SlitTube c([](double t) { return Slit(t, 7); });
    ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
    LoopOptions width_only;
    width_only.inside_winding = 1;
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, width_only, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u) << "the width rule merged a wide gap";
  }
  SlitTube c([](double t) { return Slit(t, 7); });
  LoopOptions winding_only;
  winding_only.min_width = 0;
  ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, winding_only, &c.h.reeb, nullptr).ok());
  EXPECT_TRUE(c.h.reeb.FindLoops().empty());
  EXPECT_EQ(c.h.reeb.Nodes().size(), 20u);
}

TEST(SimplifyLoops, SharesTheInwardNormalsItComputes) {
  SlitTube c([](double t) { return Slit(t, 7); });
  LoopOptions winding_only;
  winding_only.min_width = 0;
  SurfaceSides sides(c.h.points, c.h.graph);
  ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, winding_only, &c.h.reeb, nullptr, &sides).ok());
  EXPECT_TRUE(c.h.reeb.FindLoops().empty());
  // One normal per sample, pointing at the tube's axis (y = z = 0).
  ASSERT_TRUE(sides.has_inward());
  std::vector<std::array<double, 3>> inward = sides.Inward(c.h.reeb);
  ASSERT_EQ(inward.size(), c.h.points.size());
  std::size_t towards = 0;
  for (std::size_t s = 0; s < inward.size(); ++s) {
    const auto& p = c.h.points.position[s];
    towards += -(inward[s][1] * p[1] + inward[s][2] * p[2]) > 0.9 * std::hypot(p[1], p[2]);
  }
  EXPECT_GE(towards, inward.size() * 95 / 100);
  // Without loops there is nothing to judge, and nothing is computed.
  SurfaceSides none(c.h.points, c.h.graph);
  ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, winding_only, &c.h.reeb, nullptr, &none).ok());
  EXPECT_FALSE(none.has_inward());
  // Normals handed in are used as they are: turned outwards, the hole's
  // segment is outside, and the loop is kept.
  SlitTube d([](double t) { return Slit(t, 7); });
  for (auto& n : inward) n = {-n[0], -n[1], -n[2]};
  SurfaceSides outwards(d.h.points, d.h.graph, inward);
  ASSERT_TRUE(SimplifyLoops(d.h.points, d.h.graph, winding_only, &d.h.reeb, nullptr, &outwards).ok());
  EXPECT_EQ(d.h.reeb.FindLoops().size(), 1u);
}

TEST(SimplifyLoops, ArcsOfAHoleThatFaceEachOtherAreMerged) {
  // The same hole with the width, winding and whole-branch tests off: the
  // two pieces are arcs of one cross-section, open towards each other.
  // Jittered samples, so that the scan counts as closed (on the grid the
  // median winding number is 0.77).
  constexpr int kLength = 20;
  constexpr double kJitter = 0.8;
  LoopOptions facing_only;
  facing_only.min_width = 0;
  facing_only.inside_winding = 1;
  facing_only.whole_branches = false;
  {
    SlitTube c([](double t) { return Slit(t, 7); }, kLength, kJitter);
    LoopOptions off = facing_only;
    off.facing_arcs = 1;
    off.whole_branches = false;
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, off, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u) << "merged with every test off";
  }
  SlitTube c([](double t) { return Slit(t, 7); }, kLength, kJitter);
  ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
  ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, facing_only, &c.h.reeb, nullptr).ok());
  EXPECT_TRUE(c.h.reeb.FindLoops().empty());
  EXPECT_EQ(c.h.reeb.Nodes().size(), static_cast<std::size_t>(kLength));
}

// The Reeb graph of two tubes (tags 0 and 1; samples of negative tags are
// left out) along x, 0 .. 20: levels `width`
// wide in x; a level [x0, x1) for which joined(level, x0, x1) holds is one
// piece holding both tubes' cross-sections, every other level one piece per
// tube; pieces of neighbouring levels are joined when they hold the same
// tube or one holds both. Returns the pieces holding both, level 0's aside.
std::vector<std::uint32_t> BuildTwoTubeReeb(Hand& h, double width,
                                            const std::function<bool(int, double, double)>& joined) {
  h.reeb.slab = width;
  std::vector<std::uint32_t> both, prev;
  const int levels = static_cast<int>(std::lround(20 / width));
  for (int level = 0; level < levels; ++level) {
    const double x0 = level * width, x1 = x0 + width;
    auto in_level = [&, x0, x1](std::uint32_t i) {
      const double x = h.samples.pos[i][0];
      return h.samples.tag[i] >= 0 && x >= x0 - 1e-9 && x < x1 - 1e-9;
    };
    std::vector<std::uint32_t> now;
    if (joined(level, x0, x1)) {
      now.push_back(h.Node(level, in_level));
      if (level != 0) both.push_back(now.back());
    } else {
      for (int tag : {0, 1}) {
        now.push_back(h.Node(level, [&, tag](std::uint32_t i) { return in_level(i) && h.samples.tag[i] == tag; }));
      }
    }
    for (std::uint32_t a : prev) {
      for (std::uint32_t b : now) {
        if (prev.size() == 1 || now.size() == 1 || (a == prev[0]) == (b == now[0])) h.reeb.AddEdge(a, b);
      }
    }
    prev = now;
  }
  return both;
}

// Two parallel tubes along x at y = -+d, joined at both ends by a node holding
// both: a tunnel of the shape. `keep` thins the samples (AddTube's).
struct TwoTubes {
  Hand h;
  explicit TwoTubes(double d, const std::function<bool(double, double)>& keep = nullptr) {
    AddTube(h.samples, 0, {0, -d, 0}, {1, 0, 0}, 0, 20, keep);
    AddTube(h.samples, 1, {0, d, 0}, {1, 0, 0}, 0, 20, keep);
    h.Finish();
    BuildTwoTubeReeb(h, 1, [](int level, double, double) { return level == 0 || level == 19; });
  }
};

TEST(SimplifyLoops, WideTunnelIsKept) {
  // Tube surfaces 3 apart (21 spacings), the space between them empty; its
  // branches are whole rings, so they do not face each other either.
  LoopOptions facing_only;
  facing_only.min_width = 0;
  facing_only.inside_winding = 1;
  for (const LoopOptions& options : {LoopOptions{}, facing_only}) {
    TwoTubes c(2.5);
    ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
    const std::size_t nodes = c.h.reeb.Nodes().size();
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, options, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
    EXPECT_EQ(c.h.reeb.Nodes().size(), nodes);
  }
}

TEST(SimplifyLoops, AGapBetweenScrapsIsNoTunnel) {
  // The wide tunnel of two tubes 8 apart, sampled so sparsely that a slab
  // piece holds 2 rings of 7 samples (14, fewer than a cross-section's 16):
  // its loop is not kept. With 9 samples a ring (18 a piece) it is.
  auto rings_of = [](int per_ring) {
    return [per_ring](double x, double angle) {
      const long k = std::lround(angle * 63 / (2 * kPi));
      const double ring = (x - 0.2) / 0.5;  // rings at 1.2, 1.7, ...: inside their level
      return std::abs(ring - std::round(ring)) < 1e-6 && k % (63 / per_ring) == 0;
    };
  };
  TwoTubes scraps(4, rings_of(7));
  ASSERT_EQ(scraps.h.reeb.FindLoops().size(), 1u);
  for (std::uint32_t v : scraps.h.reeb.Nodes()) {
    if (scraps.h.reeb.level(v) != 0 && scraps.h.reeb.level(v) != 19) {
      ASSERT_EQ(scraps.h.reeb.members(v).size(), 14u);
    }
  }
  ASSERT_TRUE(SimplifyLoops(scraps.h.points, scraps.h.graph, LoopOptions{}, &scraps.h.reeb, nullptr).ok());
  EXPECT_TRUE(scraps.h.reeb.FindLoops().empty());

  TwoTubes sections(4, rings_of(9));
  ASSERT_EQ(sections.h.reeb.FindLoops().size(), 1u);
  ASSERT_TRUE(SimplifyLoops(sections.h.points, sections.h.graph, LoopOptions{}, &sections.h.reeb, nullptr).ok());
  EXPECT_EQ(sections.h.reeb.FindLoops().size(), 1u);
}

TEST(SimplifyLoops, TwoSeparateTubesCloseTogetherAreNotFused) {
  // Surfaces 0.28 apart (2 spacings, under min_width): the loop counts as a
  // sampling gap, but the two pieces together are no circle.
  // It is cut where its pieces share the fewest edges, and no node holds
  // samples of both tubes.
  TwoTubes c(1.14);
  ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
  const std::size_t nodes = c.h.reeb.Nodes().size();
  ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
  EXPECT_EQ(c.h.reeb.FindLoops().size(), 0u);
  EXPECT_EQ(c.h.reeb.Nodes().size(), nodes);
  for (std::uint32_t v : c.h.reeb.Nodes()) {
    if (c.h.reeb.level(v) == 0 || c.h.reeb.level(v) == 19) continue;  // the joined ends
    std::set<int> tags;
    for (std::uint32_t s : c.h.reeb.members(v)) tags.insert(c.h.samples.tag[s]);
    EXPECT_EQ(tags.size(), 1u) << "node " << v << " fuses the tubes";
  }
}

// The wide tunnel of TwoTubes(2.5), with tube 1's samples thinned by
// `keep1` (AddTube's). The tubes are one piece at levels 0 and 19 (x < 1 and
// x >= 19), two at every other level. A third tube far away, a path of its
// own (tag -1), stands for the rest of a closed scan: with it and jittered
// samples the scan counts as closed.
struct TunnelWithThinnedTube {
  Hand h;
  explicit TunnelWithThinnedTube(const std::function<bool(double, double)>& keep1) {
    constexpr double kJitter = 0.8;
    AddTube(h.samples, 0, {0, -2.5, 0}, {1, 0, 0}, 0, 20, nullptr, kJitter);
    AddTube(h.samples, 1, {0, 2.5, 0}, {1, 0, 0}, 0, 20, keep1, kJitter);
    AddTube(h.samples, -1, {0, 30, 0}, {1, 0, 0}, 0, 20, nullptr, kJitter);
    h.Finish();
    BuildTwoTubeReeb(h, 1, [](int level, double, double) { return level == 0 || level == 19; });
    std::uint32_t prev = 0;
    for (int level = 0; level < 20; ++level) {
      const std::uint32_t v = h.Node(level, [&](std::uint32_t i) {
        const double x = h.samples.pos[i][0];
        return h.samples.tag[i] == -1 && x >= level - 1e-9 && x < level + 1 - 1e-9;
      });
      if (level > 0) h.reeb.AddEdge(prev, v);
      prev = v;
    }
  }
};

// Tube 1 seen, between x = x0 and x1, only within an arc of `arc` radians on
// its far side from tube 0 (the rest of it lies in an opening of the scan).
struct TunnelSeenInPart : TunnelWithThinnedTube {
  TunnelSeenInPart(double arc, double x0, double x1)
      : TunnelWithThinnedTube([=](double x, double angle) {
          return x < x0 - 1e-9 || x > x1 - 1e-9 || std::abs(angle - kPi) < arc / 2;
        }) {}
};

TEST(SimplifyLoops, ALoopWhoseBranchIsNowhereHalfARingIsAnOpening) {
  // Tube 1 seen as a third of a ring (mean inward normal 0.83, over a half
  // ring's 2 / pi) all along the loop: the tunnel's other tests hold (wide,
  // outside by the winding number, a whole ring on the other side facing
  // nothing), and the loop is cut.
  constexpr double kThird = 2 * kPi / 3;
  {
    TunnelSeenInPart c(kThird, 1, 19);
    ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
    const std::size_t nodes = c.h.reeb.Nodes().size();
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
    EXPECT_TRUE(c.h.reeb.FindLoops().empty());
    EXPECT_EQ(c.h.reeb.Nodes().size(), nodes);
  }
  // The same with the test off: the loop stays.
  {
    TunnelSeenInPart c(kThird, 1, 19);
    LoopOptions off;
    off.whole_branches = false;
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, off, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
  }
  // Two thirds of a ring (0.41) is a tube's cross-section: the loop stays.
  {
    TunnelSeenInPart c(2 * kThird, 1, 19);
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
  }
  // A third of a ring over part of the branch only (a hole in the scan), whole
  // rings at the other levels: a tunnel, and the loop stays.
  {
    TunnelSeenInPart c(kThird, 6, 14);
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
  }
}

TEST(SimplifyLoops, ALoopWithABranchOfScrapsOnlyIsNoTunnel) {
  // Tube 1 sampled between x = 0.5 and 19.5 as 7 samples on a ring every 0.5 in x
  // (pieces of 14 samples, fewer than a cross-section's 16): the widest pair
  // is a whole ring and a scrap, which the scrap test alone lets through,
  // but no piece of that branch is a cross-section, and the loop goes. With
  // 9 samples a ring (pieces of 18) it stays.
  auto rings_of = [](int per_ring) {
    return [per_ring](double x, double angle) {
      if (x < 0.5 || x > 19.5) return true;  // whole rings only well inside levels 0 and 19
      const long k = std::lround(angle * 63 / (2 * kPi));
      const double ring = (x - 0.2) / 0.5;  // rings at 1.2, 1.7, ...: inside their level
      return std::abs(ring - std::round(ring)) < 1e-6 && k % (63 / per_ring) == 0;
    };
  };
  {
    TunnelWithThinnedTube c(rings_of(7));
    ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
    for (std::uint32_t v : c.h.reeb.Nodes()) {
      const std::int64_t level = c.h.reeb.level(v);
      if (level == 0 || level == 19 || c.h.samples.tag[c.h.reeb.members(v)[0]] != 1) continue;
      ASSERT_EQ(c.h.reeb.members(v).size(), 14u) << "level " << level;
    }
    ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
    EXPECT_TRUE(c.h.reeb.FindLoops().empty());
  }
  TunnelWithThinnedTube c(rings_of(9));
  ASSERT_TRUE(SimplifyLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
  EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
}

// ---- RevealHiddenLoops -----------------------------------------------------------

// A thin tube of radius r along y at x = cx, z = 0, from y0 to y1: rings
// every 0.1 in y, samples about 0.1 apart around them (tag `tag`).
void AddRung(Samples& s, int tag, double cx, double r, double y0, double y1) {
  const int around = std::max(6, static_cast<int>(std::lround(2 * kPi * r / 0.1)));
  for (int i = 0; y0 + 0.1 * i <= y1 + 1e-9; ++i) {
    for (int k = 0; k < around; ++k) {
      const double t = 2 * kPi * k / around;
      s.pos.push_back({cx + r * std::cos(t), y0 + 0.1 * i, r * std::sin(t)});
      s.tag.push_back(tag);
    }
  }
}

// Two tubes along x at y = -+d (tags 0, 1), levels 1 wide in x, joined by
// two thin rungs (tag 2) across the gap: one at x = 9.2 (in the lower half of
// level 9), one at x = 10.25 (level 10). Between them lies a tunnel, x 9.4 ..
// 10.05, that no level holds apart: levels 9 and 10 are one piece each, and
// the Reeb graph is a tree (two tubes merging into them and parting after).
// Only the upper half of level 9 holds the two tubes apart.
struct HiddenTunnel {
  Hand h;
  std::uint32_t level9 = 0;
  // `keep` thins the tubes' samples (AddTube's).
  explicit HiddenTunnel(double d, const std::function<bool(double, double)>& keep = nullptr) {
    // Jittered (as ArcsOfAHoleThatFaceEachOtherAreMerged): on the grid the
    // scan does not count as closed.
    AddTube(h.samples, 0, {0, -d, 0}, {1, 0, 0}, 0, 20, keep, 0.8);
    AddTube(h.samples, 1, {0, d, 0}, {1, 0, 0}, 0, 20, keep, 0.8);
    const double surface = d - 1;  // the tubes' surfaces lie at y = -+surface
    AddRung(h.samples, 2, 9.2, 0.2, -surface - 0.02, surface + 0.02);
    AddRung(h.samples, 2, 10.25, 0.2, -surface - 0.02, surface + 0.02);
    h.Finish();
    const std::vector<std::uint32_t> both =
        BuildTwoTubeReeb(h, 1, [](int level, double, double) { return level == 9 || level == 10; });
    level9 = both.front();
    h.DistanceAlongX();
  }
};

TEST(RevealHiddenLoops, ATunnelInsideOneSlabPieceBecomesALoop) {
  HiddenTunnel c(2);  // tube surfaces 2 apart: 20 spacings
  ASSERT_TRUE(c.h.reeb.FindLoops().empty());
  ASSERT_EQ(c.h.reeb.level(c.level9), 9);
  const std::size_t nodes = c.h.reeb.Nodes().size();
  auto in_nodes = [&] {
    std::vector<int> count(c.h.points.size(), 0);
    for (std::uint32_t v : c.h.reeb.Nodes()) {
      for (std::uint32_t s : c.h.reeb.members(v)) ++count[s];
    }
    return count;
  };
  const std::vector<int> before = in_nodes();
  ASSERT_TRUE(RevealHiddenLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
  EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
  EXPECT_EQ(c.h.reeb.Nodes().size(), nodes + 2);
  EXPECT_FALSE(c.h.reeb.alive(c.level9));
  // The two new pieces: each tube's part of level 9's upper half, whole.
  std::size_t parts = 0;
  for (std::uint32_t v : c.h.reeb.Nodes()) {
    if (c.h.reeb.level(v) != 9) continue;
    std::set<int> tags;
    bool upper = true;
    for (std::uint32_t s : c.h.reeb.members(v)) {
      tags.insert(c.h.samples.tag[s]);
      upper = upper && c.h.samples.pos[s][0] >= 9.5;
    }
    if (tags.size() == 1 && upper) {
      ++parts;
      EXPECT_NE(*tags.begin(), 2);
      EXPECT_GE(c.h.reeb.members(v).size(), 4u * 63u);  // 5 rings, jittered across the half's bounds
      EXPECT_EQ(c.h.reeb.neighbors(v).size(), 2u);  // the rest of level 9, and level 10
    }
  }
  EXPECT_EQ(parts, 2u);
  // Each sample in the node it was in, or in one of the three level 9 is now.
  EXPECT_EQ(in_nodes(), before);
}

TEST(RevealHiddenLoops, DisabledTooNarrowOrArcsLeaveThePiece) {
  {
    HiddenTunnel c(2);
    LoopOptions off;
    off.reveal_hidden = false;
    ASSERT_TRUE(RevealHiddenLoops(c.h.points, c.h.graph, off, &c.h.reeb, nullptr).ok());
    EXPECT_TRUE(c.h.reeb.FindLoops().empty());
    EXPECT_TRUE(c.h.reeb.alive(c.level9));
  }
  {
    // Tube surfaces 0.28 apart (2 spacings, under min_width's 2.5): a gap the
    // sampling cannot resolve.
    HiddenTunnel c(1.14);
    ASSERT_TRUE(c.h.reeb.FindLoops().empty());
    ASSERT_TRUE(RevealHiddenLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).ok());
    EXPECT_TRUE(c.h.reeb.FindLoops().empty());
    EXPECT_TRUE(c.h.reeb.alive(c.level9));
    // The width test alone refuses it; with it off as well as the others,
    // the gap would be a loop.
    LoopOptions width_only, none;
    width_only.inside_winding = 1;
    width_only.facing_arcs = 1;
    none = width_only;
    none.min_width = 0;
    HiddenTunnel d(1.14);
    ASSERT_TRUE(RevealHiddenLoops(d.h.points, d.h.graph, width_only, &d.h.reeb, nullptr).ok());
    EXPECT_TRUE(d.h.reeb.FindLoops().empty());
    HiddenTunnel e(1.14);
    ASSERT_TRUE(RevealHiddenLoops(e.h.points, e.h.graph, none, &e.h.reeb, nullptr).ok());
    EXPECT_EQ(e.h.reeb.FindLoops().size(), 1u);
  }
  {
    // One tube with a hole in its surface across the upper half of level 9
    // (two strips of 14 samples missing): there the piece is two arcs of one
    // ring, and the space between them is the tube's inside.
    Hand h;
    AddTube(h.samples, 0, {0, 0, 0}, {1, 0, 0}, 0, 20,
            [](double x, double t) { return !(x >= 9.5 - 1e-9 && x < 10 - 1e-9 && Slit(t, 7)); }, 0.8);
    h.Finish();
    h.reeb.slab = 1;
    std::uint32_t prev = ReebGraph::kNone, level9 = ReebGraph::kNone;
    for (int level = 0; level < 20; ++level) {
      const std::uint32_t v = h.Node(level, [&](std::uint32_t i) {
        const double x = h.samples.pos[i][0];
        return x >= level - 1e-9 && x < level + 1 - 1e-9;
      });
      if (prev != ReebGraph::kNone) h.reeb.AddEdge(prev, v);
      if (level == 9) level9 = v;
      prev = v;
    }
    h.DistanceAlongX();
    const ReebGraph original = h.reeb;
    ASSERT_TRUE(RevealHiddenLoops(h.points, h.graph, LoopOptions{}, &h.reeb, nullptr).ok());
    EXPECT_TRUE(h.reeb.FindLoops().empty());
    EXPECT_TRUE(h.reeb.alive(level9));
    // Refused with the winding test off, and with the facing test off.
    LoopOptions no_winding, no_facing;
    no_winding.inside_winding = 1;
    no_facing.facing_arcs = 1;
    for (const LoopOptions& o : {no_winding, no_facing}) {
      ReebGraph r = original;
      ASSERT_TRUE(RevealHiddenLoops(h.points, h.graph, o, &r, nullptr).ok());
      EXPECT_TRUE(r.FindLoops().empty());
    }
  }
  {
    // The tunnel again, but at it (x 9.5 .. 10) the tubes keep only the top
    // 140 degrees of their rings: the two parts are arcs, not cross-sections,
    // and their mean inward normals are longer than a half ring's. With the
    // winding and facing tests off they are still refused; whole rings are
    // not.
    LoopOptions lax;
    lax.inside_winding = 1;
    lax.facing_arcs = 1;
    HiddenTunnel arcs(2, [](double x, double t) {
      const bool at_tunnel = x >= 9.5 - 1e-9 && x < 10 - 1e-9;
      return !at_tunnel || std::abs(t - kPi / 2) <= 70 * kPi / 180;  // AddTube's angle pi / 2 lies at +z
    });
    ASSERT_TRUE(RevealHiddenLoops(arcs.h.points, arcs.h.graph, lax, &arcs.h.reeb, nullptr).ok());
    EXPECT_TRUE(arcs.h.reeb.FindLoops().empty());
    HiddenTunnel rings(2);
    ASSERT_TRUE(RevealHiddenLoops(rings.h.points, rings.h.graph, lax, &rings.h.reeb, nullptr).ok());
    EXPECT_EQ(rings.h.reeb.FindLoops().size(), 1u);
  }
}

TEST(RevealHiddenLoops, NeedsTheGeodesicDistances) {
  HiddenTunnel c(2);
  c.h.reeb.distance.clear();
  EXPECT_EQ(RevealHiddenLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, nullptr).code(),
            absl::StatusCode::kInvalidArgument);
}

// ---- SplitKisses -----------------------------------------------------------------

// The Reeb graph of two tubes that touch for x in 8.6 .. 11.4, joined at the
// bottom (level 0 holds both, like legs at a hip), free at the top: where they
// touch each slab is one piece holding both cross-sections, so the Reeb graph
// has a loop closing there. Returns those pieces.
std::vector<std::uint32_t> BuildKissReeb(Hand& h, double width = 1) {
  return BuildTwoTubeReeb(h, width, [](int level, double x0, double x1) { return level == 0 || (x1 > 8.6 && x0 < 11.4); });
}

// Two tubes crossing like an X in 3-D: A along (1, 0.3, 0) at z = +1, B along
// (1, -0.3, 0) at z = -1; their surfaces touch at x = 10 and lie within an
// edge's reach (0.17) of each other for x in 8.6 .. 11.4.
struct Kiss {
  Hand h;
  std::vector<std::uint32_t> kiss;
  Kiss() {
    AddTube(h.samples, 0, {0, -3, 1}, {1, 0.3, 0}, 0, 20);
    AddTube(h.samples, 1, {0, 3, -1}, {1, -0.3, 0}, 0, 20);
    h.Finish();
    kiss = BuildKissReeb(h);
  }
};

// The same X, both tubes bending together where they touch: their axes rise
// by `bow` (in z, across the contact) in a smooth bump over x = 7.5 .. 12.5,
// so that a straight line between the centroids of a tube's pieces below and
// above the contact runs through the other tube there (rings in the planes
// x = const, 63 samples each, 0.1 apart in x). Levels of 0.5: six pieces
// hold both tubes.
struct BentKiss {
  Hand h;
  std::vector<std::uint32_t> kiss;
  double bow;
  explicit BentKiss(double bow_) : bow(bow_) {
    for (int tag : {0, 1}) {
      for (int i = 0; i < 200; ++i) {
        const double x = 0.1 * i;
        const Vec3 c = Axis(tag, x);
        for (int k = 0; k < 63; ++k) {
          const double t = 2 * kPi * k / 63;
          h.samples.pos.push_back({x, c[1] + std::cos(t), c[2] + std::sin(t)});
          h.samples.tag.push_back(tag);
        }
      }
    }
    h.Finish();
    kiss = BuildKissReeb(h, 0.5);
  }
  // Tube `tag`'s axis at x.
  Vec3 Axis(int tag, double x) const {
    const double side = tag == 0 ? 1 : -1;
    const double u = (x - 10) / 2.5;
    const double rise = std::abs(u) < 1 ? bow * std::pow(std::cos(0.5 * kPi * u), 2) : 0.0;
    return {x, side * (-3 + 0.3 * x), side + rise};
  }
};

// The Reeb graph's free ends (nodes of one neighbour).
std::size_t EndCount(const ReebGraph& r) {
  std::size_t ends = 0;
  for (std::uint32_t v : r.Nodes()) ends += r.neighbors(v).size() == 1;
  return ends;
}

// Every node above the bottom holds samples of one tube only, and each tube
// is a path again from the bottom to its free end.
void ExpectTubesApart(const Hand& h) {
  for (std::uint32_t v : h.reeb.Nodes()) {
    if (h.reeb.level(v) == 0) continue;
    int tags[2] = {0, 0};
    for (std::uint32_t s : h.reeb.members(v)) ++tags[h.samples.tag[s]];
    EXPECT_TRUE(tags[0] == 0 || tags[1] == 0)
        << "node " << v << " at level " << h.reeb.level(v) << " holds " << tags[0] << " + " << tags[1];
  }
  EXPECT_EQ(EndCount(h.reeb), 2u);
}

TEST(SplitKisses, TwoTouchingTubesAreSplit) {
  Kiss c;
  ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
  const std::size_t before = c.h.reeb.Nodes().size();
  ASSERT_TRUE(SplitKisses(c.h.points, c.h.graph, KissOptions{}, &c.h.reeb, nullptr).ok());
  EXPECT_TRUE(c.h.reeb.FindLoops().empty());
  for (std::uint32_t v : c.kiss) EXPECT_FALSE(c.h.reeb.alive(v));
  EXPECT_EQ(c.h.reeb.Nodes().size(), before + 4);  // 4 pieces, each in two
  EXPECT_EQ(Components(c.h.reeb), 1u);
  ExpectTubesApart(c.h);
}

TEST(SplitKisses, TubesBendingWhereTheyTouchAreSplitAlongTheirSurfaces) {
  // Bent by 1.4 radii where they touch: a straight axis through a tube's
  // pieces below and above the contact passes near the other tube, and half
  // of that tube's cross-section would go with it. Grown along each tube's
  // surface, every piece's halves stay on their own tubes: each new node's
  // centroid lies within half a radius of its tube's axis (the straight
  // split puts some 0.68 radii off, this one at most 0.33).
  BentKiss c(1.4);
  ASSERT_EQ(c.h.reeb.FindLoops().size(), 1u);
  const std::size_t before = c.h.reeb.Nodes().size();
  ASSERT_TRUE(SplitKisses(c.h.points, c.h.graph, KissOptions{}, &c.h.reeb, nullptr).ok());
  EXPECT_TRUE(c.h.reeb.FindLoops().empty());
  for (std::uint32_t v : c.kiss) EXPECT_FALSE(c.h.reeb.alive(v));
  EXPECT_EQ(c.h.reeb.Nodes().size(), before + c.kiss.size());
  EXPECT_EQ(Components(c.h.reeb), 1u);
  for (std::uint32_t v : c.h.reeb.Nodes()) {
    if (c.h.reeb.level(v) == 0) continue;
    Vec3 centroid{0, 0, 0};
    int tags[2] = {0, 0};
    for (std::uint32_t s : c.h.reeb.members(v)) {
      for (int a = 0; a < 3; ++a) centroid[a] += c.h.samples.pos[s][a] / double(c.h.reeb.members(v).size());
      ++tags[c.h.samples.tag[s]];
    }
    const Vec3 axis = c.Axis(tags[1] > tags[0] ? 1 : 0, centroid[0]);
    EXPECT_LT(std::hypot(centroid[1] - axis[1], centroid[2] - axis[2]), 0.5)
        << "node " << v << " at level " << c.h.reeb.level(v) << " holds " << tags[0] << " + " << tags[1];
  }
  EXPECT_EQ(EndCount(c.h.reeb), 2u);
}

TEST(SplitKisses, DisabledOrNotPinchedLeavesTheLoop) {
  {
    Kiss c;
    KissOptions off;
    off.enabled = false;
    ASSERT_TRUE(SplitKisses(c.h.points, c.h.graph, off, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
  }
  {
    Kiss c;
    KissOptions strict;
    strict.pinch_ratio = 0;  // nothing counts as pinched
    ASSERT_TRUE(SplitKisses(c.h.points, c.h.graph, strict, &c.h.reeb, nullptr).ok());
    EXPECT_EQ(c.h.reeb.FindLoops().size(), 1u);
  }
  {
    // A real tunnel (two tubes joined at both ends) is no kiss.
    TwoTubes t(2.5);
    ASSERT_TRUE(SplitKisses(t.h.points, t.h.graph, KissOptions{}, &t.h.reeb, nullptr).ok());
    EXPECT_EQ(t.h.reeb.FindLoops().size(), 1u);
  }
}

TEST(ReebCleanup, Cancelled) {
  Kiss c;
  RunControl control;
  control.Cancel();
  EXPECT_EQ(SplitKisses(c.h.points, c.h.graph, KissOptions{}, &c.h.reeb, &control).code(),
            absl::StatusCode::kCancelled);
  EXPECT_EQ(SimplifyLoops(c.h.points, c.h.graph, LoopOptions{}, &c.h.reeb, &control).code(),
            absl::StatusCode::kCancelled);
  HiddenTunnel hidden(2);
  EXPECT_EQ(
      RevealHiddenLoops(hidden.h.points, hidden.h.graph, LoopOptions{}, &hidden.h.reeb, &control).code(),
      absl::StatusCode::kCancelled);
  BridgeCase b({{0, 5}, {5.5, 10.5}});
  EXPECT_EQ(BridgeGaps(b.points, b.graph, BridgeOptions{}, &b.r, &control).code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ogskel
