// ogskel/core/slab_reduction.h: reduction of the octree graph by geodesic
// slabs, ogskel's default in place of the paper's E/V reduction.
//
// Why: measured on synthetic tubes, the E/V reduction of paper Sec. 2.2 lets
// merges run along a branch as well as across it (at an open end the axis is
// not a primary direction, and V-pairs follow any vertex that has grown along
// the axis), so a straight tube of 20k points reduces to two half-tubes joined
// by five spurious cycles (see bench/RESULTS.md). Labels alone cannot tell a
// merge across a branch from one along it. Geodesic distance on the octree
// graph can: its level sets cut every branch across. So each connected
// component of the graph is cut into slabs of geodesic distance from an
// extremity, each connected piece of a slab becomes one vertex (its weighted
// centroid, paper Eq. 3), and two pieces are joined when an octree-graph edge
// joins them (a Reeb graph of geodesic distance, after Verroust & Lazarus
// 2000). Branches split and loops close where the level sets do, so junctions
// and cycles of the shape are kept.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/octree_graph.h"
#include "ogskel/core/reduction.h"
#include "ogskel/core/run_control.h"

namespace ogskel {

struct SlabOptions {
  // Slab thickness in units of the point-weighted median leaf width. A level
  // set of geodesic distance from a point crosses a branch of radius r
  // obliquely, over up to pi r of its length, and a thin slab of such a
  // crossing falls apart into pieces that are not face- or edge-adjacent (a
  // "ladder" of spurious cycles). Measured on the synthetic suite (20k points,
  // 3 seeds x 9 conditions x 5 shapes), correct topology rose from 40% at 2
  // widths to 71% at 5; the refinement step then cuts each branch piece back
  // into nodes one leaf width apart. Valid: > 0.
  double slab_width = 5.0;
  // Second pass, in units of the local branch radius (0 disables): slabs of
  // geodesic distance measured with each edge divided by the radius of the
  // first-pass piece it lies in. Valid: >= 0.
  double local_slab_width = 0;
};

// Geodesic distance along the octree graph (edge length = distance between
// cell centroids) from an extremity of each connected component: the vertex
// farthest from the component's lowest id. Deterministic; O(E log V).
struct GeodesicField {
  std::vector<double> distance;  // per vertex
  double median_width = 1;       // point-weighted median leaf width
};
// With `scale` (per vertex), an edge's length is divided by the mean scale
// of its ends.
absl::StatusOr<GeodesicField> ComputeGeodesicField(const OctreeGraph& graph,
                                                   const std::vector<double>* scale,
                                                   RunControl* control);

// ReduceBySlabs: cost two Dijkstra runs per component, O(E log V).
// Deterministic (ties by vertex id).
absl::StatusOr<ReducedGraph> ReduceBySlabs(const OctreeGraph& graph, const SlabOptions& options,
                                           RunControl* control);

}  // namespace ogskel
