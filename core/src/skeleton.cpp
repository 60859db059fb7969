#include "ogskel/core/skeleton.h"

#include <numeric>

namespace ogskel {

SkeletonTopology ComputeTopology(const Skeleton& skeleton) {
  const std::size_t v = skeleton.nodes.size();
  std::vector<std::uint32_t> parent(v);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<std::uint32_t> degree(v, 0);
  std::uint64_t components = v;
  for (const auto& e : skeleton.edges) {
    if (e[0] >= v || e[1] >= v) continue;  // malformed edges are not counted
    ++degree[e[0]];
    ++degree[e[1]];
    const std::uint32_t a = find(e[0]), b = find(e[1]);
    if (a != b) {
      parent[a] = b;
      --components;
    }
  }
  SkeletonTopology t;
  t.components = components;
  std::uint64_t valid_edges = 0;
  for (const auto& e : skeleton.edges) valid_edges += (e[0] < v && e[1] < v);
  t.cycles = valid_edges + components - v;
  for (std::uint32_t d : degree) {
    if (d == 0) ++t.isolated;
    if (d == 1) ++t.endpoints;
    if (d >= 3) ++t.junctions;
  }
  return t;
}

}  // namespace ogskel
