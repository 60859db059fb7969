// ogskel/core/neighbor_graph.h: which working points are neighbours on the
// shape (beyond the paper).
//
// The paper joins face-adjacent octree cells by a moment criterion (Eq. 2.2).
// Cells that share a face but hold the two sides of a narrow gap (an arm beside
// the torso, the two sides of a hole) pass it, and the skeleton then cuts across
// the gap. Here two samples are joined only when they are close on the scale of
// the local sample spacing, so nothing is ever connected across a gap wider
// than about two spacings (GEL's local separators and most point-based
// skeletonizers use the same rule).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/working_points.h"

namespace ogskel {

struct NeighborGraphOptions {
  // The local spacing s_i of a sample is the distance to its k-th nearest
  // sample; k = 8 averages out the randomness of a scan's sampling while
  // staying local. Valid: 2 .. 32.
  int spacing_neighbors = 8;
  // Samples i, j are neighbours when |p_i - p_j| <= edge_radius * max(s_i, s_j).
  // 1.2 joins about ten neighbours per sample on a surface and keeps gaps
  // wider than about two spacings open. Valid: 0.5 .. 4.
  double edge_radius = 1.2;
  // Stray points (in the air, or a scanner's mixed pixels): samples whose
  // spacing exceeds stray_factor times the median spacing are dropped. 0
  // disables. Valid: 0, or 1.5 .. 100.
  double stray_factor = 3.0;
  // Also dropped: samples whose spacing exceeds local_stray_factor times the
  // median spacing of their own k nearest samples. A stray point near the
  // surface stays under the global test, but it is sparse beside the denser
  // samples it floats over, and with the edge rule's max(s_i, s_j) its wide
  // spacing reaches across to the surfaces on both sides of a narrow gap (the
  // camel's legs, the knot's strands, under realmesh's 2 % stray points). On
  // a surface the ratio stays near 1, at a one-sided view's silhouette and
  // under noise mostly below 2: realmesh's clean, holes and sparse scans (seed
  // 5000) lose no sample, its noisy and one-sided ones 0-10 of 30-40k, those
  // with 2 % strays 24-84 more than the global test. Over realmesh's twelve
  // samplings 765 of 924 cases pass against 748 without it (20 gained, 3
  // lost, all with stray points), realmesh_more.py 61 against 59,
  // topology_eval at 15k points 267 of 360 against 264 (bench/RESULTS.md).
  // 0 disables. Valid: 0, or 1.5 .. 100.
  double local_stray_factor = 2.0;
};

// NeighborGraph: undirected edges between the kept samples, as a compressed
// adjacency (each edge in both lists), neighbours of i sorted by index.
struct NeighborGraph {
  std::vector<char> stray;          // per sample: dropped before the graph
  std::vector<double> spacing;      // s_i (0 for strays)
  double median_spacing = 0;        // median s_i of the kept samples (> 0)
  std::vector<std::uint32_t> offset;  // size() + 1
  std::vector<std::uint32_t> neighbor;
  std::vector<float> length;        // |p_i - p_j| per entry
  // Per sample: the unit normal of its tangent plane, unoriented (the
  // least-variance direction of its 1-ring, or 2-ring where that is the
  // flatter fit), (0, 0, 0) for strays and samples with fewer than two
  // neighbours. The winding number orients them (inward normals).
  std::vector<std::array<double, 3>> normal;

  std::size_t size() const { return spacing.size(); }
  std::uint32_t degree(std::uint32_t i) const { return offset[i + 1] - offset[i]; }
};

// BuildNeighborGraph: a uniform grid (a k-d tree for isolated samples) gives
// each sample's k nearest, strays are found on all samples, spacings and
// edges among the rest. About O(S) for S samples on a surface. Errors:
// InvalidArgument when no sample is left, Cancelled.
absl::StatusOr<NeighborGraph> BuildNeighborGraph(const WorkingPoints& points,
                                                 const NeighborGraphOptions& options,
                                                 RunControl* control);

}  // namespace ogskel
