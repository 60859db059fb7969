// tests/core/stage_util.h: the default pipeline's stages run one by one, and
// hand-made working points, for the stage tests.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/reeb_graph.h"
#include "ogskel/core/working_points.h"
#include "test_clouds.h"

namespace ogskel::testing_util {

using Vec3 = std::array<double, 3>;

// The octree skeletonize() sorts the points with (one leaf: K = N).
inline Octree SortOctree(PointCloudView cloud) {
  OctreeOptions sort_only;
  sort_only.max_points_per_leaf = static_cast<std::uint32_t>(cloud.size);
  auto tree = BuildOctree(cloud, sort_only, nullptr);
  EXPECT_TRUE(tree.ok()) << tree.status();
  return tree.ok() ? *std::move(tree) : Octree{};
}

struct Stages {
  Octree tree;
  WorkingPoints points;
  NeighborGraph graph;
};

inline Stages Prepare(const Cloud& cloud, const SamplingOptions& sampling = {},
                      const NeighborGraphOptions& neighbors = {}) {
  Stages s;
  s.tree = SortOctree(View(cloud));
  auto points = SampleCloud(s.tree, View(cloud), sampling, nullptr);
  EXPECT_TRUE(points.ok()) << points.status();
  if (points.ok()) s.points = *std::move(points);
  auto graph = BuildNeighborGraph(s.points, neighbors, nullptr);
  EXPECT_TRUE(graph.ok()) << graph.status();
  if (graph.ok()) s.graph = *std::move(graph);
  return s;
}

// Working points at the given positions, one input point each (point i is
// sample i).
inline WorkingPoints HandPoints(const std::vector<Vec3>& positions) {
  WorkingPoints w;
  w.position = positions;
  w.weight.assign(positions.size(), 1);
  w.first.resize(positions.size() + 1);
  std::iota(w.first.begin(), w.first.end(), 0u);
  return w;
}

// The octree whose sorted order is the identity (labels of hand-made points).
inline Octree IdentityOrder(std::size_t n) {
  Octree t;
  t.sorted_points.resize(n);
  std::iota(t.sorted_points.begin(), t.sorted_points.end(), 0u);
  return t;
}

// A ring of `count` samples of radius r around `centre`, perpendicular to
// `axis` (0, 1, 2), starting at angle `phase`.
inline std::vector<Vec3> RingSamples(const Vec3& centre, double r, int count, int axis = 0,
                                     double phase = 0) {
  std::vector<Vec3> out;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  for (int k = 0; k < count; ++k) {
    const double t = phase + 2 * 3.14159265358979323846 * k / count;
    Vec3 p = centre;
    p[u] += r * std::cos(t);
    p[v] += r * std::sin(t);
    out.push_back(p);
  }
  return out;
}

// Independent cycles E - V + C of the alive part of a Reeb graph.
inline std::size_t Betti1(const ReebGraph& r) {
  const std::vector<std::uint32_t> nodes = r.Nodes();
  std::vector<std::uint32_t> parent(r.capacity());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::size_t edges = 0, components = nodes.size();
  for (std::uint32_t v : nodes) {
    for (std::uint32_t u : r.neighbors(v)) {
      if (u < v) continue;
      ++edges;
      const std::uint32_t a = find(u), b = find(v);
      if (a != b) {
        parent[a] = b;
        --components;
      }
    }
  }
  return edges + components - nodes.size();
}

}  // namespace ogskel::testing_util
