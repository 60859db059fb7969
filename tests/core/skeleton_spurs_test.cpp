// PruneSkeletonSpurs on tiny hand-made skeletons: a spur whose tip lies in
// the junction's ball goes (its weight and labels to the junction), a limb
// stays, a path is left alone, and min_reach 0 turns the pass off.
#include <array>
#include <cstdint>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeleton_spurs.h"

namespace ogskel {
namespace {

SkeletonNode Node(double x, double y, double radius, double weight = 10) {
  SkeletonNode n;
  n.position = {x, y, 0};
  n.radius = radius;
  n.weight = weight;
  return n;
}

// A trunk along x (nodes 0 .. 4, radius 1, junction at node 2, x = 2), a
// bump of two nodes from the junction reaching 0.5 up (nodes 5, 6, radius 0.2)
// and, when `limb`, a limb of three nodes reaching 4 down (nodes 7 .. 9,
// radius 0.3). One labelled point per node.
Skeleton Trunk(bool limb) {
  Skeleton sk;
  for (int i = 0; i < 5; ++i) sk.nodes.push_back(Node(i, 0, 1));
  sk.nodes.push_back(Node(2, 0.3, 0.2, 3));
  sk.nodes.push_back(Node(2, 0.5, 0.2, 2));
  sk.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {2, 5}, {5, 6}};
  if (limb) {
    for (int i = 1; i <= 3; ++i) sk.nodes.push_back(Node(2, -1.0 - i, 0.3));
    sk.edges.push_back({2, 7});
    sk.edges.push_back({7, 8});
    sk.edges.push_back({8, 9});
  }
  for (std::uint32_t v = 0; v < sk.nodes.size(); ++v) sk.point_labels.push_back(v);
  return sk;
}

TEST(PruneSkeletonSpurs, BumpInsideTheJunctionsBallGoes) {
  Skeleton sk = Trunk(false);
  PruneSkeletonSpurs(SpurOptions{}, &sk);
  ASSERT_EQ(sk.nodes.size(), 5u);
  const std::vector<std::array<std::uint32_t, 2>> path = {{0, 1}, {1, 2}, {2, 3}, {3, 4}};
  EXPECT_EQ(sk.edges, path);
  EXPECT_DOUBLE_EQ(sk.nodes[2].weight, 10 + 3 + 2);
  const std::vector<std::uint32_t> labels = {0, 1, 2, 3, 4, 2, 2};
  EXPECT_EQ(sk.point_labels, labels);
}

TEST(PruneSkeletonSpurs, LimbStaysAndNodesKeepTheirOrder) {
  Skeleton sk = Trunk(true);
  PruneSkeletonSpurs(SpurOptions{}, &sk);
  ASSERT_EQ(sk.nodes.size(), 8u);  // the bump's two nodes went
  EXPECT_DOUBLE_EQ(sk.nodes[5].position[1], -2);  // the limb, renumbered 5 .. 7
  const std::vector<std::array<std::uint32_t, 2>> edges = {{0, 1}, {1, 2}, {2, 3}, {2, 5},
                                                           {3, 4}, {5, 6}, {6, 7}};
  EXPECT_EQ(sk.edges, edges);
  EXPECT_EQ(sk.point_labels[6], 2u);
  EXPECT_EQ(sk.point_labels[9], 7u);
}

TEST(PruneSkeletonSpurs, PathAndDisabledPassAreLeftAlone) {
  Skeleton path;
  for (int i = 0; i < 3; ++i) path.nodes.push_back(Node(0.1 * i, 0, 1));
  path.edges = {{0, 1}, {1, 2}};
  PruneSkeletonSpurs(SpurOptions{}, &path);
  EXPECT_EQ(path.nodes.size(), 3u);  // short, but a path has no junction

  Skeleton sk = Trunk(false);
  SpurOptions off;
  off.min_reach = 0;
  PruneSkeletonSpurs(off, &sk);
  EXPECT_EQ(sk.nodes.size(), 7u);
  EXPECT_EQ(sk.edges.size(), 6u);
}

// A branch PruneSpurs deferred (SpurOptions::defer_thin_limbs) from the trunk's
// junction (node 2, radius 1), going down: its tip is node 5 + count - 1.
// `reach`: the tip's distance from the junction; `radius`: every node's.
Skeleton TrunkWithBranch(double reach, double radius, int count) {
  Skeleton sk;
  for (int i = 0; i < 5; ++i) sk.nodes.push_back(Node(i, 0, 1));
  sk.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}};
  for (int i = 1; i <= count; ++i) {
    sk.nodes.push_back(Node(2, -reach * i / count, radius));
    sk.edges.push_back({i == 1 ? 2u : std::uint32_t(4 + i - 1), std::uint32_t(4 + i)});
  }
  return sk;
}

TEST(PruneSkeletonSpurs, ADeferredBranchStaysOnlyAsALimbLongerThanItIsWide) {
  struct Case {
    double reach, radius;
    bool kept;
  };
  // Reach 3, radius 0.3: 2 beyond the junction's ball (radius 1), more than
  // the tip's radius and than the branch's width 0.6 (a thumb). Reach 1.5,
  // radius 0.3: 0.5 beyond, more than the radius but less than the width
  // (the fist's far end). Reach 1.15, radius 0.1: 0.15 beyond, more than the
  // radius, less than the width 0.2.
  for (const Case& c : {Case{3, 0.3, true}, Case{1.5, 0.3, false}, Case{1.15, 0.1, false}}) {
    SCOPED_TRACE("reach " + std::to_string(c.reach) + ", radius " + std::to_string(c.radius));
    Skeleton sk = TrunkWithBranch(c.reach, c.radius, 3);
    Skeleton plain = sk;
    PruneSkeletonSpurs(SpurOptions{}, &sk, {7});
    EXPECT_EQ(sk.nodes.size(), c.kept ? 8u : 5u);
    // Not deferred, only the junction's ball counts, and every one of these
    // tips lies beyond it.
    PruneSkeletonSpurs(SpurOptions{}, &plain);
    EXPECT_EQ(plain.nodes.size(), 8u);
  }
}

TEST(PruneSkeletonSpurs, ADeferredTipMustReachPastTheBallByItsOwnRadius) {
  // A wide tip (radius 0.6) 1.5 from the junction: beyond the ball (1) by
  // 0.5, less than its own radius. Its chain is thin (0.1), so the width
  // test alone would keep it.
  Skeleton sk = TrunkWithBranch(1.5, 0.1, 3);
  sk.nodes[7].radius = 0.6;
  Skeleton thin_tip = sk;
  thin_tip.nodes[7].radius = 0.1;
  PruneSkeletonSpurs(SpurOptions{}, &sk, {7});
  EXPECT_EQ(sk.nodes.size(), 5u);
  PruneSkeletonSpurs(SpurOptions{}, &thin_tip, {7});
  EXPECT_EQ(thin_tip.nodes.size(), 8u);
}

}  // namespace
}  // namespace ogskel
