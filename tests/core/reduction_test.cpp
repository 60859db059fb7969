// Reduction of the octree graph: the paper's E/V rules (ReduceGraph) on
// hand-built graphs, the label-mask helpers, and invariants on real octree
// graphs (the paper's path, raw mode).
#include "ogskel/core/reduction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/octree_graph.h"
#include "ogskel/synthetic/shapes.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

// A hand-built octree graph.
struct HandGraph {
  OctreeGraph g;
  std::uint32_t Vertex(double x, double y, double z, double count = 1, double width = 1) {
    CellMoments m;
    m.count = count;
    m.mean = {x, y, z};
    g.moments.push_back(m);
    g.cell_width.push_back(width);
    return static_cast<std::uint32_t>(g.moments.size() - 1);
  }
  void Edge(std::uint32_t from, std::uint32_t to, int label) {
    g.edges.push_back({from, to, static_cast<std::uint8_t>(label)});
  }
};

ReducedGraph Reduce(const OctreeGraph& g, const ReductionOptions& options = {}) {
  auto r = ReduceGraph(g, options, nullptr);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *std::move(r) : ReducedGraph{};
}

// Invariants of any reduced graph of `g`.
void CheckReduced(const OctreeGraph& g, const ReducedGraph& r) {
  ASSERT_EQ(r.vertex_of_input.size(), g.moments.size());
  std::vector<int> used(r.moments.size(), 0);
  std::vector<double> count(r.moments.size(), 0);
  for (std::size_t v = 0; v < g.moments.size(); ++v) {
    ASSERT_LT(r.vertex_of_input[v], r.moments.size());
    used[r.vertex_of_input[v]] = 1;
    count[r.vertex_of_input[v]] += g.moments[v].count;
  }
  for (std::size_t i = 0; i < r.moments.size(); ++i) {
    EXPECT_TRUE(used[i]) << "reduced vertex " << i << " absorbed nothing";
    EXPECT_DOUBLE_EQ(r.moments[i].count, count[i]);
  }
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    EXPECT_LT(r.edges[i][0], r.edges[i][1]);
    EXPECT_LT(r.edges[i][1], r.moments.size());
    if (i > 0) {
      EXPECT_LT(r.edges[i - 1], r.edges[i]);
    }
  }
  // Every input edge either lies inside a reduced vertex or is a reduced edge
  // (labels are inherited, nothing is reconnected elsewhere) and vice versa.
  std::set<std::array<std::uint32_t, 2>> expected;
  for (const FaceAdjacency& e : g.edges) {
    std::uint32_t a = r.vertex_of_input[e.from], b = r.vertex_of_input[e.to];
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    expected.insert({a, b});
  }
  const std::set<std::array<std::uint32_t, 2>> got(r.edges.begin(), r.edges.end());
  EXPECT_EQ(got, expected);
}

TEST(LabelMasks, VdimVdrPrimary) {
  auto bit = [](int label) { return 1u << label; };
  EXPECT_EQ(Vdim(0), 0);
  EXPECT_EQ(Vdim(bit(kPosX)), 1);
  EXPECT_EQ(Vdim(bit(kPosX) | bit(kNegY) | bit(kPosZ)), 3);
  EXPECT_EQ(Vdim(0x3f), 6);
  EXPECT_TRUE(VdrIsZero(0));
  EXPECT_TRUE(VdrIsZero(bit(kPosX) | bit(kNegX)));
  EXPECT_TRUE(VdrIsZero(0x3f));
  EXPECT_TRUE(VdrIsZero(bit(kPosY) | bit(kNegY) | bit(kPosZ) | bit(kNegZ)));
  EXPECT_FALSE(VdrIsZero(bit(kPosX)));
  EXPECT_FALSE(VdrIsZero(bit(kNegZ)));
  EXPECT_FALSE(VdrIsZero(bit(kPosX) | bit(kNegX) | bit(kPosY)));
  EXPECT_FALSE(VdrIsZero(bit(kPosX) | bit(kPosY)));
  for (int axis = 0; axis < 3; ++axis) {
    const unsigned both = bit(2 * axis) | bit(2 * axis + 1);
    EXPECT_TRUE(IsPrimaryAxis(both, axis));
    EXPECT_TRUE(IsPrimaryAxis(0x3f, axis));
    EXPECT_FALSE(IsPrimaryAxis(bit(2 * axis), axis));
    EXPECT_FALSE(IsPrimaryAxis(bit(2 * axis + 1), axis));
    EXPECT_FALSE(IsPrimaryAxis(0x3f & ~both, axis));
    for (int other = 0; other < 3; ++other) {
      if (other != axis) {
        EXPECT_FALSE(IsPrimaryAxis(both, other));
      }
    }
  }
  EXPECT_EQ(OppositeLabel(kPosX), kNegX);
  EXPECT_EQ(OppositeLabel(kNegZ), kPosZ);
  EXPECT_EQ(LabelAxis(kNegY), 1);
}

// c with two +x neighbours u, w that are adjacent to each other (u -> w: +y):
// a V-pair.
struct VPairGraph {
  HandGraph h;
  std::uint32_t c, u, w;
  explicit VPairGraph(bool adjacent) {
    c = h.Vertex(0, 0.5, 0, 4, 1);
    u = h.Vertex(0.75, 0.25, 0, 3, 0.5);
    w = h.Vertex(0.75, 0.75, 0, 1, 0.5);
    h.Edge(c, u, kPosX);
    h.Edge(c, w, kPosX);
    if (adjacent) h.Edge(u, w, kPosY);
  }
};

TEST(ReduceGraph, VPairOfAdjacentSameLabelNeighboursMerges) {
  VPairGraph vp(true);
  const ReducedGraph r = Reduce(vp.h.g);
  CheckReduced(vp.h.g, r);
  ASSERT_EQ(r.moments.size(), 2u);
  EXPECT_EQ(r.v_merges, 1u);
  EXPECT_EQ(r.e_merges, 0u);
  EXPECT_EQ(r.vertex_of_input[vp.u], r.vertex_of_input[vp.w]);
  EXPECT_NE(r.vertex_of_input[vp.c], r.vertex_of_input[vp.u]);
  ASSERT_EQ(r.edges.size(), 1u);
  // Paper Eq. 3: the weighted centroid (3 * 0.25 + 1 * 0.75) / 4 in y.
  const CellMoments& m = r.moments[r.vertex_of_input[vp.u]];
  EXPECT_DOUBLE_EQ(m.count, 4);
  EXPECT_DOUBLE_EQ(m.mean[0], 0.75);
  EXPECT_DOUBLE_EQ(m.mean[1], 0.375);
  EXPECT_DOUBLE_EQ(m.mean[2], 0);
  // Moments add: the spread between the two centroids appears in yy.
  EXPECT_DOUBLE_EQ(m.cov[3], 0.75 * 0.25 * 0.5 * 0.5);
  // The untouched vertex keeps its moments.
  EXPECT_DOUBLE_EQ(r.moments[r.vertex_of_input[vp.c]].count, 4);
  EXPECT_DOUBLE_EQ(r.moments[r.vertex_of_input[vp.c]].mean[1], 0.5);
}

TEST(ReduceGraph, VPairRequiresAdjacencyByDefault) {
  VPairGraph vp(false);
  const ReducedGraph strict = Reduce(vp.h.g);
  CheckReduced(vp.h.g, strict);
  EXPECT_EQ(strict.moments.size(), 3u);
  EXPECT_EQ(strict.v_merges, 0u);
  EXPECT_NE(strict.vertex_of_input[vp.u], strict.vertex_of_input[vp.w]);

  ReductionOptions loose;
  loose.v_pair_requires_adjacency = false;
  const ReducedGraph r = Reduce(vp.h.g, loose);
  CheckReduced(vp.h.g, r);
  EXPECT_EQ(r.moments.size(), 2u);
  EXPECT_EQ(r.v_merges, 1u);
  EXPECT_EQ(r.vertex_of_input[vp.u], r.vertex_of_input[vp.w]);
}

// A 3 x 2 grid (x = 0..2, y = 0..1):
//   a' - w - b'
//   |    |   |
//   a  - u - b
// u = {+x, -x, +y}: vdr = +y != 0, x primary; u -> w is along y, not primary:
// an E-pair. Merging it makes (a, a') and (b, b') V-pairs of u + w.
TEST(ReduceGraph, EPairAlongNonPrimaryAxisMergesThenVPairsFollow) {
  HandGraph h;
  const std::uint32_t u = h.Vertex(1, 0, 0), w = h.Vertex(1, 1, 0);
  const std::uint32_t a = h.Vertex(0, 0, 0), b = h.Vertex(2, 0, 0);
  const std::uint32_t a2 = h.Vertex(0, 1, 0), b2 = h.Vertex(2, 1, 0);
  h.Edge(a, u, kPosX);
  h.Edge(u, b, kPosX);
  h.Edge(a2, w, kPosX);
  h.Edge(w, b2, kPosX);
  h.Edge(u, w, kPosY);
  h.Edge(a, a2, kPosY);
  h.Edge(b, b2, kPosY);
  const ReducedGraph r = Reduce(h.g);
  CheckReduced(h.g, r);
  EXPECT_EQ(r.e_merges, 1u);
  EXPECT_EQ(r.v_merges, 2u);
  ASSERT_EQ(r.moments.size(), 3u);
  EXPECT_EQ(r.vertex_of_input[u], r.vertex_of_input[w]);
  EXPECT_EQ(r.vertex_of_input[a], r.vertex_of_input[a2]);
  EXPECT_EQ(r.vertex_of_input[b], r.vertex_of_input[b2]);
  EXPECT_EQ(r.edges.size(), 2u);  // a path a - u - b
  const CellMoments& mid = r.moments[r.vertex_of_input[u]];
  EXPECT_DOUBLE_EQ(mid.count, 2);
  EXPECT_DOUBLE_EQ(mid.mean[0], 1);
  EXPECT_DOUBLE_EQ(mid.mean[1], 0.5);
}

// u = {-x: a, +x: b, +y: c}, b = {-x: u, +y: d, -y: e, +z: f}. The only
// dimension-keeping E-pair is u + b, along x, a primary direction of u; b has
// the higher vdim so it does not start the pair. Nothing may merge.
HandGraph PrimaryGraph(bool with_f) {
  HandGraph h;
  const std::uint32_t u = h.Vertex(0, 0, 0), b = h.Vertex(1, 0, 0);
  const std::uint32_t a = h.Vertex(-1, 0, 0), c = h.Vertex(0, 1, 0);
  const std::uint32_t d = h.Vertex(1, 1, 0), e = h.Vertex(1, -1, 0);
  h.Edge(a, u, kPosX);
  h.Edge(u, b, kPosX);
  h.Edge(u, c, kPosY);
  h.Edge(b, d, kPosY);
  h.Edge(e, b, kPosY);
  if (with_f) h.Edge(b, h.Vertex(1, 0, 1), kPosZ);
  return h;
}

TEST(ReduceGraph, EPairAlongPrimaryDirectionIsRefused) {
  const HandGraph h = PrimaryGraph(true);
  const ReducedGraph r = Reduce(h.g);
  CheckReduced(h.g, r);
  EXPECT_EQ(r.e_merges, 0u);
  EXPECT_EQ(r.v_merges, 0u);
  EXPECT_EQ(r.moments.size(), h.g.moments.size());
  EXPECT_NE(r.vertex_of_input[0], r.vertex_of_input[1]);

  // Control: without f, b has vdim 3 = vdim(u) and starts the pair itself;
  // for b the axis x is not primary, so b + u merges.
  const HandGraph h2 = PrimaryGraph(false);
  const ReducedGraph r2 = Reduce(h2.g);
  CheckReduced(h2.g, r2);
  EXPECT_GE(r2.e_merges, 1u);
  EXPECT_EQ(r2.vertex_of_input[0], r2.vertex_of_input[1]);
}

// u = {-x: a, +x: b, +y: w}, w = {-y: u, +z: d, -z: e}: u + w would have
// {+-x, +-z}, vdim 4 > 3. Refused from both sides.
HandGraph VdimGraph(bool raise) {
  HandGraph h;
  const std::uint32_t u = h.Vertex(0, 0, 0), w = h.Vertex(0, 1, 0);
  const std::uint32_t a = h.Vertex(-1, 0, 0), b = h.Vertex(1, 0, 0);
  const std::uint32_t d = h.Vertex(raise ? 0 : 1, 1, raise ? 1 : 0);
  const std::uint32_t e = h.Vertex(raise ? 0 : -1, 1, raise ? -1 : 0);
  h.Edge(a, u, kPosX);
  h.Edge(u, b, kPosX);
  h.Edge(u, w, kPosY);
  h.Edge(w, d, raise ? kPosZ : kPosX);
  h.Edge(e, w, raise ? kPosZ : kPosX);
  return h;
}

TEST(ReduceGraph, VdimRaisingMergeIsRefused) {
  const HandGraph h = VdimGraph(true);
  const ReducedGraph r = Reduce(h.g);
  CheckReduced(h.g, r);
  EXPECT_EQ(r.e_merges + r.v_merges, 0u);
  EXPECT_EQ(r.moments.size(), 6u);
  // Control: with w's other edges along x, u + w keeps vdim and merges.
  const HandGraph h2 = VdimGraph(false);
  const ReducedGraph r2 = Reduce(h2.g);
  CheckReduced(h2.g, r2);
  EXPECT_GE(r2.e_merges, 1u);
  EXPECT_EQ(r2.vertex_of_input[0], r2.vertex_of_input[1]);
}

TEST(ReduceGraph, PrimaryRuleKeepsAChainFromCollapsing) {
  HandGraph h;
  for (int i = 0; i < 3; ++i) h.Vertex(i, 0, 0, 1 + i);
  h.Edge(0, 1, kPosX);
  h.Edge(1, 2, kPosX);
  const ReducedGraph r = Reduce(h.g);
  CheckReduced(h.g, r);
  EXPECT_EQ(r.moments.size(), 3u);
  EXPECT_EQ(r.edges.size(), 2u);
  ReductionOptions no_primary;
  no_primary.e_pair_requires_primary = false;
  const ReducedGraph collapsed = Reduce(h.g, no_primary);
  CheckReduced(h.g, collapsed);
  EXPECT_EQ(collapsed.moments.size(), 1u);
  EXPECT_TRUE(collapsed.edges.empty());
  EXPECT_EQ(collapsed.e_merges, 2u);
  // Eq. 3 over everything: (0 * 1 + 1 * 2 + 2 * 3) / 6.
  EXPECT_DOUBLE_EQ(collapsed.moments[0].count, 6);
  EXPECT_DOUBLE_EQ(collapsed.moments[0].mean[0], 8.0 / 6);
}

TEST(ReduceGraph, MinEdgesGuardBlocksEPairs) {
  // The E-pair graph of the 3 x 2 grid: u and w have 3 edges each, so a
  // guard of 4 blocks the E-pair (and, with it, the V-pairs it creates).
  HandGraph h;
  const std::uint32_t u = h.Vertex(1, 0, 0), w = h.Vertex(1, 1, 0);
  const std::uint32_t a = h.Vertex(0, 0, 0), b = h.Vertex(2, 0, 0);
  const std::uint32_t a2 = h.Vertex(0, 1, 0), b2 = h.Vertex(2, 1, 0);
  h.Edge(a, u, kPosX);
  h.Edge(u, b, kPosX);
  h.Edge(a2, w, kPosX);
  h.Edge(w, b2, kPosX);
  h.Edge(u, w, kPosY);
  h.Edge(a, a2, kPosY);
  h.Edge(b, b2, kPosY);
  ReductionOptions guard;
  guard.e_pair_min_edges = 4;
  const ReducedGraph r = Reduce(h.g, guard);
  CheckReduced(h.g, r);
  EXPECT_EQ(r.moments.size(), 6u);
  guard.e_pair_min_edges = 3;
  const ReducedGraph r3 = Reduce(h.g, guard);
  EXPECT_EQ(r3.moments.size(), 3u);
}

TEST(ReduceGraph, EmptyAndEdgelessGraphs) {
  const ReducedGraph empty = Reduce(OctreeGraph{});
  EXPECT_TRUE(empty.moments.empty());
  EXPECT_TRUE(empty.vertex_of_input.empty());
  HandGraph h;
  h.Vertex(0, 0, 0);
  h.Vertex(5, 0, 0);
  const ReducedGraph r = Reduce(h.g);
  CheckReduced(h.g, r);
  EXPECT_EQ(r.moments.size(), 2u);
}

OctreeGraph GraphOfScan(synthetic::Shape shape, std::uint64_t points, std::uint32_t k) {
  synthetic::ScanOptions so;
  so.points = points;
  so.seed = 5;
  const synthetic::Scan scan = synthetic::GenerateScan(shape, so);
  const PointCloudView view{scan.xyz.data(), scan.xyz.size() / 3};
  auto tree = BuildOctree(view, OctreeOptions{k, 20}, nullptr);
  EXPECT_TRUE(tree.ok());
  auto graph = BuildOctreeGraph(*tree, view, GraphOptions{}, nullptr);
  EXPECT_TRUE(graph.ok());
  return *std::move(graph);
}

bool SameReduced(const ReducedGraph& a, const ReducedGraph& b) {
  if (a.moments.size() != b.moments.size()) return false;
  for (std::size_t i = 0; i < a.moments.size(); ++i) {
    if (a.moments[i].count != b.moments[i].count || a.moments[i].mean != b.moments[i].mean ||
        a.moments[i].cov != b.moments[i].cov) {
      return false;
    }
  }
  return a.edges == b.edges && a.vertex_of_input == b.vertex_of_input &&
         a.e_merges == b.e_merges && a.v_merges == b.v_merges;
}

TEST(ReduceGraph, RealGraphInvariantsAndDeterminism) {
  for (synthetic::Shape shape : {synthetic::Shape::kTube, synthetic::Shape::kY}) {
    const OctreeGraph g = GraphOfScan(shape, 8000, 12);
    ASSERT_GT(g.edges.size(), 100u);
    const ReducedGraph r1 = Reduce(g);
    CheckReduced(g, r1);
    EXPECT_LT(r1.moments.size(), g.moments.size());
    EXPECT_GT(r1.e_merges + r1.v_merges, 0u);
    EXPECT_EQ(r1.moments.size() + r1.e_merges + r1.v_merges, g.moments.size());
    const ReducedGraph r2 = Reduce(g);
    EXPECT_TRUE(SameReduced(r1, r2));
  }
}

TEST(ReduceGraph, Cancelled) {
  const OctreeGraph g = GraphOfScan(synthetic::Shape::kTube, 20000, 4);
  RunControl control;
  control.Cancel();
  EXPECT_EQ(ReduceGraph(g, {}, &control).status().code(), absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ogskel
