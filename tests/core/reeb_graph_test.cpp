// Reeb graph of geodesic distance (reeb_graph.h): a tube gives a path, a ring
// one loop, a Y one junction; nodes partition the kept samples and are joined
// exactly where their samples are neighbours; FindLoops finds E - V + C loops;
// LoopPath; the mutable graph's operations.
#include "ogskel/core/reeb_graph.h"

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

struct Built {
  testing_util::Stages stages;
  ReebGraph reeb;
};

Built Build(const Cloud& cloud, const ReebGraphOptions& options = {}) {
  Built b;
  b.stages = testing_util::Prepare(cloud);
  auto reeb = BuildReebGraph(b.stages.points, b.stages.graph, options, nullptr);
  EXPECT_TRUE(reeb.ok()) << reeb.status();
  if (reeb.ok()) b.reeb = *std::move(reeb);
  return b;
}

Cloud Scan(synthetic::Shape shape, std::uint64_t points = 15000, std::uint64_t seed = 1) {
  synthetic::ScanOptions o;
  o.points = points;
  o.seed = seed;
  return synthetic::GenerateScan(shape, o).xyz;
}

std::vector<std::size_t> DegreeCounts(const ReebGraph& r) {
  std::vector<std::size_t> count(8, 0);
  for (std::uint32_t v : r.Nodes()) ++count[std::min<std::size_t>(r.neighbors(v).size(), 7)];
  return count;
}

// Structural invariants of a freshly built Reeb graph.
void ExpectConsistent(const Built& b) {
  const WorkingPoints& w = b.stages.points;
  const NeighborGraph& g = b.stages.graph;
  const ReebGraph& r = b.reeb;
  EXPECT_DOUBLE_EQ(r.slab, ReebGraphOptions{}.slab_width * g.median_spacing);
  std::vector<std::uint32_t> node_of(w.size(), ReebGraph::kNone);
  for (std::uint32_t v : r.Nodes()) {
    EXPECT_FALSE(r.members(v).empty()) << "node " << v;
    EXPECT_TRUE(r.absorbed(v).empty());
    for (std::uint32_t s : r.members(v)) {
      ASSERT_LT(s, w.size());
      EXPECT_EQ(node_of[s], ReebGraph::kNone) << "sample " << s << " in two nodes";
      node_of[s] = v;
      EXPECT_FALSE(g.stray[s]) << "stray sample " << s << " in node " << v;
    }
  }
  // Edges: exactly between nodes whose samples are neighbours; never between
  // two pieces of one slab (they would be one piece).
  std::set<std::pair<std::uint32_t, std::uint32_t>> want;
  for (std::uint32_t s = 0; s < w.size(); ++s) {
    for (std::uint32_t e = g.offset[s]; e < g.offset[s + 1]; ++e) {
      const std::uint32_t a = node_of[s], c = node_of[g.neighbor[e]];
      if (a != ReebGraph::kNone && c != ReebGraph::kNone && a != c) want.insert(std::minmax(a, c));
    }
  }
  std::set<std::pair<std::uint32_t, std::uint32_t>> got;
  for (std::uint32_t v : r.Nodes()) {
    const std::vector<std::uint32_t>& nb = r.neighbors(v);
    EXPECT_TRUE(std::is_sorted(nb.begin(), nb.end()));
    for (std::uint32_t u : nb) {
      EXPECT_TRUE(r.alive(u));
      EXPECT_NE(r.level(u), r.level(v)) << "edge inside slab " << r.level(v);
      got.insert(std::minmax(u, v));
    }
  }
  EXPECT_EQ(got, want);
}

TEST(ReebGraph, TubeIsAPath) {
  const Built b = Build(Scan(synthetic::Shape::kTube));
  ExpectConsistent(b);
  const std::vector<std::size_t> deg = DegreeCounts(b.reeb);
  EXPECT_EQ(deg[1], 2u);
  EXPECT_EQ(deg[0] + deg[3] + deg[4] + deg[5] + deg[6] + deg[7], 0u);
  EXPECT_TRUE(b.reeb.FindLoops().empty());
  // The tube is 16 long plus its caps: about 18 / slab levels.
  EXPECT_GT(b.reeb.Nodes().size(), 10u);
}

// ReebGraphOptions::slab_phase moves every boundary by that share of a slab:
// the cap around the source (level 0) is thinner at 1/2, the tube stays a
// path, and at 1 the pieces are phase 0's, each one level up.
TEST(ReebGraph, SlabPhaseShiftsTheBoundaries) {
  const Cloud cloud = Scan(synthetic::Shape::kTube);
  ReebGraphOptions half, whole;
  half.slab_phase = 0.5;
  whole.slab_phase = 1;
  const Built at0 = Build(cloud), at_half = Build(cloud, half), at1 = Build(cloud, whole);
  ExpectConsistent(at_half);
  ExpectConsistent(at1);
  const auto cap = [](const ReebGraph& r) {
    std::size_t size = 0, count = 0;
    for (std::uint32_t v : r.Nodes()) {
      if (r.level(v) != 0) continue;
      size += r.members(v).size();
      ++count;
    }
    EXPECT_EQ(count, 1u);
    return size;
  };
  EXPECT_LT(cap(at_half.reeb), cap(at0.reeb));
  const std::vector<std::size_t> deg = DegreeCounts(at_half.reeb);
  EXPECT_EQ(deg[1], 2u);
  EXPECT_EQ(deg[0] + deg[3] + deg[4] + deg[5] + deg[6] + deg[7], 0u);
  ASSERT_EQ(at1.reeb.capacity(), at0.reeb.capacity());
  for (std::uint32_t v = 0; v < at0.reeb.capacity(); ++v) {
    EXPECT_EQ(at1.reeb.members(v), at0.reeb.members(v));
    EXPECT_EQ(at1.reeb.neighbors(v), at0.reeb.neighbors(v));
    EXPECT_EQ(at1.reeb.level(v), at0.reeb.level(v) + 1);
  }
}

TEST(ReebGraph, RingIsOneLoop) {
  const Built b = Build(Scan(synthetic::Shape::kRing));
  ExpectConsistent(b);
  const std::vector<ReebGraph::Loop> loops = b.reeb.FindLoops();
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(testing_util::Betti1(b.reeb), 1u);
  // The loop (its top and its path) runs all the way round the ring (major
  // radius 6): no gap of more than 45 degrees between its nodes' centroids.
  std::vector<std::uint32_t> loop = b.reeb.LoopPath(loops[0]);
  ASSERT_FALSE(loop.empty());
  loop.push_back(loops[0].top);
  std::vector<double> angles;
  for (std::uint32_t v : loop) {
    double x = 0, y = 0;
    for (std::uint32_t s : b.reeb.members(v)) {
      x += b.stages.points.position[s][0];
      y += b.stages.points.position[s][1];
    }
    angles.push_back(std::atan2(y, x));
  }
  std::sort(angles.begin(), angles.end());
  double widest = angles.front() + 2 * 3.14159265358979 - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i) widest = std::max(widest, angles[i] - angles[i - 1]);
  EXPECT_LT(widest, 3.14159265358979 / 4);
}

TEST(ReebGraph, YHasOneJunction) {
  const Built b = Build(Scan(synthetic::Shape::kY));
  ExpectConsistent(b);
  const std::vector<std::size_t> deg = DegreeCounts(b.reeb);
  EXPECT_EQ(deg[1], 3u);
  EXPECT_EQ(deg[3], 1u);
  EXPECT_EQ(deg[4] + deg[5] + deg[6] + deg[7], 0u);
  EXPECT_TRUE(b.reeb.FindLoops().empty());
}

TEST(ReebGraph, FindLoopsCountsEMinusVPlusCOnScans) {
  for (synthetic::Shape shape : synthetic::kAllShapes) {
    SCOPED_TRACE(std::string(synthetic::ShapeName(shape)));
    const Built b = Build(Scan(shape, 8000, 3));
    ExpectConsistent(b);
    EXPECT_EQ(b.reeb.FindLoops().size(), testing_util::Betti1(b.reeb));
  }
}

TEST(ReebGraph, SmallComponentsGetNoNodesButTheHeaviestIsKept) {
  // A tube of 10000 points and, far away, a small one of 60 (0.6%), ten
  // times smaller so that it is as densely sampled (not stray points).
  Cloud cloud = Scan(synthetic::Shape::kTube, 10000);
  synthetic::ScanOptions tiny;
  tiny.points = 60;
  tiny.radius = 0.1;
  tiny.seed = 2;
  Cloud small = synthetic::GenerateScan(synthetic::Shape::kTube, tiny).xyz;
  for (std::size_t i = 0; i < small.size(); i += 3) small[i + 1] += 50;  // y + 50
  cloud.insert(cloud.end(), small.begin(), small.end());
  const Built b = Build(cloud);
  ExpectConsistent(b);
  std::size_t in_nodes = 0, far = 0;
  for (std::uint32_t v : b.reeb.Nodes()) {
    for (std::uint32_t s : b.reeb.members(v)) {
      ++in_nodes;
      far += b.stages.points.position[s][1] > 25;
    }
  }
  EXPECT_EQ(far, 0u);
  EXPECT_GT(in_nodes, 9900u);
  // min_component_fraction = 1: only the heaviest component.
  ReebGraphOptions all;
  all.min_component_fraction = 1;
  const Built only = Build(cloud, all);
  EXPECT_FALSE(only.reeb.Nodes().empty());
  for (std::uint32_t v : only.reeb.Nodes()) {
    for (std::uint32_t s : only.reeb.members(v)) EXPECT_LT(only.stages.points.position[s][1], 25);
  }
  // min_component_fraction = 0: both.
  ReebGraphOptions none;
  none.min_component_fraction = 0;
  const Built both = Build(cloud, none);
  std::size_t far_kept = 0;
  for (std::uint32_t v : both.reeb.Nodes()) {
    for (std::uint32_t s : both.reeb.members(v)) far_kept += both.stages.points.position[s][1] > 25;
  }
  EXPECT_GT(far_kept, 0u);
}

TEST(ReebGraph, Deterministic) {
  const Cloud cloud = Scan(synthetic::Shape::kGenus2, 10000, 4);
  const Built a = Build(cloud), b = Build(cloud);
  ASSERT_EQ(a.reeb.capacity(), b.reeb.capacity());
  for (std::uint32_t v = 0; v < a.reeb.capacity(); ++v) {
    EXPECT_EQ(a.reeb.members(v), b.reeb.members(v));
    EXPECT_EQ(a.reeb.neighbors(v), b.reeb.neighbors(v));
    EXPECT_EQ(a.reeb.level(v), b.reeb.level(v));
  }
}

TEST(ReebGraph, Cancelled) {
  const testing_util::Stages s = testing_util::Prepare(Scan(synthetic::Shape::kTube, 3000));
  RunControl control;
  control.Cancel();
  EXPECT_EQ(BuildReebGraph(s.points, s.graph, ReebGraphOptions{}, &control).status().code(),
            absl::StatusCode::kCancelled);
}

// ---- The mutable graph ---------------------------------------------------------

TEST(ReebGraphOps, AddRemoveMergeAndRemoveNode) {
  ReebGraph r;
  const std::uint32_t a = r.AddNode({0, 1}, 0), b = r.AddNode({2}, 1), c = r.AddNode({3, 4}, 2),
                      d = r.AddNode({5}, 1);
  r.AddEdge(a, b);
  r.AddEdge(b, c);
  r.AddEdge(c, d);
  r.AddEdge(d, a);
  r.AddEdge(a, a);  // ignored
  r.AddEdge(b, a);  // already there
  EXPECT_EQ(r.neighbors(a), (std::vector<std::uint32_t>{b, d}));
  EXPECT_EQ(r.Nodes(), (std::vector<std::uint32_t>{a, b, c, d}));
  EXPECT_EQ(r.FindLoops().size(), 1u);
  // Merge(b, d): d's samples and edges go to b.
  r.Merge(b, d);
  EXPECT_FALSE(r.alive(d));
  EXPECT_EQ(r.members(b), (std::vector<std::uint32_t>{2, 5}));
  EXPECT_EQ(r.neighbors(b), (std::vector<std::uint32_t>{a, c}));
  EXPECT_EQ(r.neighbors(a), (std::vector<std::uint32_t>{b}));
  EXPECT_EQ(r.Nodes(), (std::vector<std::uint32_t>{a, b, c}));
  EXPECT_TRUE(r.FindLoops().empty());
  // Remove(c, heir a): c's samples are absorbed by a, its edges are gone.
  r.Remove(c, a);
  EXPECT_FALSE(r.alive(c));
  EXPECT_EQ(r.members(a), (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(r.absorbed(a), (std::vector<std::uint32_t>{3, 4}));
  EXPECT_EQ(r.neighbors(b), (std::vector<std::uint32_t>{a}));
  // Absorbed samples follow a later merge, and a removal to nobody drops them.
  r.Merge(b, a);
  EXPECT_EQ(r.absorbed(b), (std::vector<std::uint32_t>{3, 4}));
  EXPECT_EQ(r.members(b), (std::vector<std::uint32_t>{2, 5, 0, 1}));
  r.Remove(b, ReebGraph::kNone);
  EXPECT_TRUE(r.Nodes().empty());
  EXPECT_EQ(r.capacity(), 4u);  // ids stay used
  r.RemoveEdge(a, b);           // no edge: nothing happens
}

TEST(ReebGraphOps, FindLoopsCountsEMinusVPlusCOnRandomGraphs) {
  std::mt19937_64 rng(51);
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE(trial);
    ReebGraph r;
    const int n = 1 + int(rng() % 30);
    for (int v = 0; v < n; ++v) r.AddNode({std::uint32_t(v)}, std::int64_t(rng() % 6));
    const int edges = int(rng() % (2 * n + 1));
    for (int e = 0; e < edges; ++e) r.AddEdge(std::uint32_t(rng() % n), std::uint32_t(rng() % n));
    if (trial % 3 == 0 && n > 3) {
      r.Merge(0, 1);
      r.Remove(2, 0);
    }
    const std::vector<ReebGraph::Loop> loops = r.FindLoops();
    EXPECT_EQ(loops.size(), testing_util::Betti1(r));
    for (const ReebGraph::Loop& l : loops) {
      EXPECT_TRUE(r.alive(l.top));
      // a and b are lower neighbours of the top (by level, then id).
      for (std::uint32_t x : {l.a, l.b}) {
        const auto& nb = r.neighbors(l.top);
        EXPECT_TRUE(std::binary_search(nb.begin(), nb.end(), x));
        EXPECT_LT(std::make_pair(r.level(x), x), std::make_pair(r.level(l.top), l.top));
      }
      // The path joins a and b below the top, through adjacent nodes.
      const std::vector<std::uint32_t> path = r.LoopPath(l);
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.front(), l.a);
      EXPECT_EQ(path.back(), l.b);
      for (std::size_t i = 0; i < path.size(); ++i) {
        EXPECT_NE(path[i], l.top);
        EXPECT_LE(std::make_pair(r.level(path[i]), path[i]), std::make_pair(r.level(l.top), l.top));
        if (i > 0) {
          const auto& nb = r.neighbors(path[i - 1]);
          EXPECT_TRUE(std::binary_search(nb.begin(), nb.end(), path[i]));
        }
      }
    }
  }
}

// The documented pairing: a loop's a and b were already connected below its
// top. Here the top v has three lower neighbours d1, d2, d3 (in id order);
// only d2 and d3 are connected below it (through e), so the one loop is
// v - d2 - e - d3, not v - d1 ... d3.
TEST(ReebGraphOps, FindLoopsPairsNeighboursConnectedBelowTheTop) {
  ReebGraph r;
  const std::uint32_t e = r.AddNode({0}, 0), d1 = r.AddNode({1}, 1), d2 = r.AddNode({2}, 1),
                      d3 = r.AddNode({3}, 1), v = r.AddNode({4}, 2);
  r.AddEdge(e, d2);
  r.AddEdge(e, d3);
  for (std::uint32_t d : {d1, d2, d3}) r.AddEdge(v, d);
  const std::vector<ReebGraph::Loop> loops = r.FindLoops();
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].top, v);
  EXPECT_EQ(std::minmax(loops[0].a, loops[0].b), std::minmax(d2, d3));
  const std::vector<std::uint32_t> path = r.LoopPath(loops[0]);
  ASSERT_EQ(path.size(), 3u) << "no path below the top between the loop's two neighbours";
  EXPECT_EQ(path[1], e);
}

TEST(ReebGraphOps, BranchRunsFromATipToTheFirstNodeOfAnotherDegree) {
  // A Y: tips a, b, c; a - a1 - a2 - j, b - j, j - c1 - c.
  ReebGraph r;
  const std::uint32_t a = r.AddNode({0}, 0), a1 = r.AddNode({1}, 1), a2 = r.AddNode({2}, 2),
                      j = r.AddNode({3}, 3), b = r.AddNode({4}, 2), c1 = r.AddNode({5}, 4),
                      c = r.AddNode({6}, 5);
  for (auto [x, y] : {std::pair{a, a1}, {a1, a2}, {a2, j}, {b, j}, {j, c1}, {c1, c}}) r.AddEdge(x, y);
  EXPECT_EQ(r.Branch(a), (std::vector<std::uint32_t>{a, a1, a2, j}));
  EXPECT_EQ(r.Branch(b), (std::vector<std::uint32_t>{b, j}));
  EXPECT_EQ(r.Branch(c), (std::vector<std::uint32_t>{c, c1, j}));
  // A path: from either end to the other.
  ReebGraph p;
  const std::uint32_t x = p.AddNode({0}, 0), y = p.AddNode({1}, 1), z = p.AddNode({2}, 2);
  p.AddEdge(x, y);
  p.AddEdge(y, z);
  EXPECT_EQ(p.Branch(x), (std::vector<std::uint32_t>{x, y, z}));
  EXPECT_EQ(p.Branch(z), (std::vector<std::uint32_t>{z, y, x}));
}

// A diamond b(0) - l1(1) - l2(2) - t(3) - r2(2) - r1(1) - b, with a shortcut
// m(1) joining l2 and r2.
struct Diamond {
  ReebGraph r;
  std::uint32_t b, l1, l2, r1, r2, m, t;
  Diamond() {
    b = r.AddNode({0}, 0);
    l1 = r.AddNode({1}, 1);
    r1 = r.AddNode({2}, 1);
    m = r.AddNode({3}, 1);
    l2 = r.AddNode({4}, 2);
    r2 = r.AddNode({5}, 2);
    t = r.AddNode({6}, 3);
    for (auto [x, y] : {std::pair{b, l1}, {l1, l2}, {l2, t}, {b, r1}, {r1, r2}, {r2, t}, {m, l2}, {m, r2}}) {
      r.AddEdge(x, y);
    }
  }
};

TEST(ReebGraphOps, LoopPathKeepsItsLowestLevelHighest) {
  Diamond d;
  const std::vector<ReebGraph::Loop> loops = d.r.FindLoops();
  ASSERT_EQ(loops.size(), 2u);
  // Sweep order: the loop closing at r2 (through r1 and m), then at t.
  EXPECT_EQ(loops[0].top, d.r2);
  EXPECT_EQ(loops[1].top, d.t);
  EXPECT_EQ(std::minmax(loops[1].a, loops[1].b), std::minmax(d.l2, d.r2));
  // From l2 to r2 below t: through m (lowest level 1), not through b (0).
  const std::vector<std::uint32_t> path = d.r.LoopPath(loops[1]);
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[1], d.m);
  // Without the shortcut the path goes down to b.
  d.r.Remove(d.m, ReebGraph::kNone);
  const std::vector<ReebGraph::Loop> one = d.r.FindLoops();
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].top, d.t);
  const std::vector<std::uint32_t> down = d.r.LoopPath(one[0]);
  ASSERT_EQ(down.size(), 5u);
  EXPECT_EQ(down[2], d.b);
}

}  // namespace
}  // namespace ogskel

namespace ogskel {
namespace {

// Neighbour-graph edge lengths are floats: a sparse cloud whose points span
// most of the float range has infinite edge lengths and geodesic distances,
// which have no slab level (found by job_fuzzer). The call fails cleanly.
TEST(ReebGraph, DistancesThatOverflowAreAnError) {
  // Two clusters of 6 points at -3e38 and +3e38: each point's 8th neighbour,
  // and so its edges, reach across (6e38 > FLT_MAX).
  Cloud cloud;
  for (int i = 0; i < 12; ++i) {
    const double x = (i < 6 ? -3e38 : 3e38) * (1 + 0.01 * (i % 6));
    for (double v : {x, 1e36 * (i % 3), 1e36 * (i % 2)}) cloud.push_back(static_cast<float>(v));
  }
  const testing_util::Stages s = testing_util::Prepare(cloud);
  ASSERT_GT(s.points.size(), 0u);
  const auto reeb = BuildReebGraph(s.points, s.graph, ReebGraphOptions{}, nullptr);
  ASSERT_FALSE(reeb.ok());
  EXPECT_EQ(reeb.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(reeb.status().message().find("overflow"), std::string::npos) << reeb.status();
}

}  // namespace
}  // namespace ogskel
