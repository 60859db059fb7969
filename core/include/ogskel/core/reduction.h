// ogskel/core/reduction.h: reduction of the octree graph to a 1-D skeleton by
// E- and V-connections (paper Sec. 2.2, after SkelTre, Bucksch et al. 2010).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/octree_graph.h"
#include "ogskel/core/run_control.h"

namespace ogskel {

// Readings of points the paper leaves open. Defaults are what ogskel uses in
// every mode; the alternatives exist for experiments and tests.
struct ReductionOptions {
  // V-pairs: u and w must also be adjacent to each other. The paper does not
  // say; merging non-adjacent vertices would join regions that are not
  // connected, so adjacency is required by default.
  bool v_pair_requires_adjacency = true;
  // E-pairs: u must have a primary direction (an axis with edges both ways).
  // Without one, "connected at a non-primary direction" admits every edge, and
  // the free end of a chain is merged into its neighbour again and again until
  // the whole branch has collapsed into one vertex.
  bool e_pair_requires_primary = true;
  // E-pairs: both vertices need at least this many edges (0 disables). One
  // public SkelTre implementation uses 3 to keep chains from shrinking; the
  // primary-direction rule above already does that here, so it is off.
  int e_pair_min_edges = 0;
};

// The reduced graph: vertices are unions of octree-graph vertices.
struct ReducedGraph {
  std::vector<CellMoments> moments;             // per reduced vertex (mean = Eq. 3)
  std::vector<std::uint32_t> vertex_of_input;   // input vertex -> reduced vertex
  std::vector<std::array<std::uint32_t, 2>> edges;  // a < b, sorted, unique
  std::uint64_t e_merges = 0;
  std::uint64_t v_merges = 0;
};

// Label sets of one vertex as a 6-bit mask (bit = Label).
// vdim = number of distinct labels; vdr = sum of their unit vectors;
// a primary direction is an axis with both labels present (its vdr entry is 0
// although the vertex has edges along it).
inline int Vdim(unsigned mask) { return __builtin_popcount(mask); }
inline bool VdrIsZero(unsigned mask) {
  for (int axis = 0; axis < 3; ++axis) {
    const unsigned both = 3u << (2 * axis), m = mask & both;
    if (m != 0 && m != both) return false;
  }
  return true;
}
inline bool IsPrimaryAxis(unsigned mask, int axis) {
  const unsigned both = 3u << (2 * axis);
  return (mask & both) == both;
}

// ReduceGraph merges V-pairs until none is left, then one E-pair, and repeats
// until neither exists (the SkelTre schedule). A worklist of vertices whose
// neighbourhood changed, ordered by vertex id, keeps the cost near
// O(V log V); ties are broken by vertex id (Morton order of the leaves), so the
// result is deterministic. Merged vertices take the smaller id, the union of
// both edge sets minus the edge between them, and inherited labels; where both
// had an edge to the same third vertex the smaller label is kept.
absl::StatusOr<ReducedGraph> ReduceGraph(const OctreeGraph& graph,
                                         const ReductionOptions& options,
                                         RunControl* control);

}  // namespace ogskel
