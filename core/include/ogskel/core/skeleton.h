// ogskel/core/skeleton.h: the result of a run, a curve skeleton as a graph.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace ogskel {

// One skeleton node (a reduced octree-graph vertex, paper Sec. 2.3).
struct SkeletonNode {
  // Position in the input's units. In raw mode the weighted centroid of the
  // absorbed points (paper Eq. 3); in the default mode re-centred on the local
  // axis of the shape (see SkeletonizeOptions::recenter).
  std::array<double, 3> position{0, 0, 0};
  // Number of input points the node absorbed (paper Eq. 3's w).
  double weight = 0;
  // Estimated local radius of the shape around the node, input units: the
  // distance of the absorbed points from the skeleton axis. 0 when unknown.
  double radius = 0;
};

// Per-phase timings and graph sizes of one run.
struct SkeletonStats {
  std::uint64_t points = 0;
  std::uint64_t stray_points = 0;  // dropped before the octree (not in raw mode)
  std::uint32_t max_points_per_leaf = 0;  // the K used
  std::uint32_t octree_depth = 0;         // deepest leaf
  std::uint64_t leaves = 0;               // non-empty leaves = graph vertices
  std::uint64_t graph_vertices = 0;
  std::uint64_t graph_edges = 0;       // candidate face adjacencies that passed Eq. 2.2
  std::uint64_t candidate_edges = 0;   // face adjacencies before the criterion
  std::uint64_t reduced_vertices = 0;  // after the E/V reduction (paper Sec. 2.2)
  std::uint64_t reduced_edges = 0;
  std::uint64_t e_merges = 0;
  std::uint64_t v_merges = 0;
  std::uint64_t skeleton_nodes = 0;  // final, after clean-up
  std::uint64_t skeleton_edges = 0;
  std::uint64_t components = 0;  // connected components of the final skeleton
  std::uint64_t cycles = 0;      // E - V + C of the final skeleton
  double seconds_validate = 0;
  double seconds_octree = 0;
  double seconds_graph = 0;
  double seconds_reduce = 0;
  double seconds_refine = 0;
  double seconds_total = 0;
};

// Skeleton: nodes, undirected edges (each once, a < b, sorted), optional
// per-point labels and stats.
struct Skeleton {
  static constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();

  std::vector<SkeletonNode> nodes;
  std::vector<std::array<std::uint32_t, 2>> edges;
  // When requested: point_labels[i] is the index of the node that absorbed input
  // point i, or kNoNode for points dropped with a removed outlier component.
  std::vector<std::uint32_t> point_labels;
  SkeletonStats stats;
};

// Topology summary of a skeleton graph, used by tests, the CLI and stats.
struct SkeletonTopology {
  std::uint64_t components = 0;
  std::uint64_t cycles = 0;     // first Betti number: E - V + C
  std::uint64_t endpoints = 0;  // nodes of degree 1
  std::uint64_t junctions = 0;  // nodes of degree >= 3
  std::uint64_t isolated = 0;   // nodes of degree 0
};

// ComputeTopology counts components, cycles, endpoints and junctions. O(V + E).
SkeletonTopology ComputeTopology(const Skeleton& skeleton);

}  // namespace ogskel
