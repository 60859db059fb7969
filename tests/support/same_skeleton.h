// tests/support/same_skeleton.h: exact comparison of two skeletons. The
// service is deterministic (a project rule): a remote result must equal the
// in-process ogskel::skeletonize of the same cloud bit for bit.
#pragma once

#include <cstddef>

#include "gtest/gtest.h"
#include "ogskel/core/skeleton.h"

namespace ogskel::testing_support {

inline void ExpectSameSkeleton(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].position, b.nodes[i].position) << "node " << i;
    EXPECT_EQ(a.nodes[i].weight, b.nodes[i].weight) << "node " << i;
    EXPECT_EQ(a.nodes[i].radius, b.nodes[i].radius) << "node " << i;
  }
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.point_labels, b.point_labels);
  EXPECT_EQ(a.stats.points, b.stats.points);
  EXPECT_EQ(a.stats.max_points_per_leaf, b.stats.max_points_per_leaf);
  EXPECT_EQ(a.stats.leaves, b.stats.leaves);
  EXPECT_EQ(a.stats.graph_edges, b.stats.graph_edges);
  EXPECT_EQ(a.stats.skeleton_nodes, b.stats.skeleton_nodes);
  EXPECT_EQ(a.stats.cycles, b.stats.cycles);
}

}  // namespace ogskel::testing_support
