// ogskel/core/skeletonize.h: the one-call entry point of the core.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "ogskel/core/embedding.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/octree_graph.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/reeb_cleanup.h"
#include "ogskel/core/reeb_graph.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/working_points.h"

namespace ogskel {

// Options of one run: one struct per stage, each default written once, in the
// stage's header. The default pipeline (raw = false):
//   sampling  -> working points (working_points.h)
//   neighbors -> neighbour graph of the working points (neighbor_graph.h)
//   reeb      -> Reeb graph of geodesic distance (reeb_graph.h)
//   kisses, loops, bridges, spurs -> clean-up (reeb_cleanup.h)
//   embedding -> nodes, edges, radii, labels (embedding.h)
// raw = true runs the paper's method exactly: the adaptive octree (octree,
// K = sqrt(N) unless set), the octree graph with Eq. 2.2 (octree_graph), the
// E/V reduction, nodes at weighted centroids; the other stages are not used.
struct SkeletonizeOptions {
  bool raw = false;

  OctreeOptions octree;       // raw only
  GraphOptions octree_graph;  // raw only

  SamplingOptions sampling;
  NeighborGraphOptions neighbors;
  ReebGraphOptions reeb;
  KissOptions kisses;
  LoopOptions loops;
  BridgeOptions bridges;
  SpurOptions spurs;
  EmbeddingOptions embedding;

  // Fill Skeleton::point_labels (one node index per input point).
  bool compute_labels = false;
};

// ValidateOptions returns InvalidArgument naming the first option out of range
// by its path in SkeletonizeOptions (e.g. "reeb.slab_width").
absl::Status ValidateOptions(const SkeletonizeOptions& options);

// skeletonize computes the curve skeleton of `cloud`.
//
// Errors: InvalidArgument for an empty cloud, a NaN/Inf coordinate (with the
// first bad index) or an option out of range; Cancelled when `control` was
// cancelled (checked in every long loop: a cancelled run returns within
// milliseconds). Degenerate valid input (one point, all points equal, collinear
// or coplanar points) gives a small valid skeleton. `control` may be null.
//
// Deterministic: the same points (in any order, from any thread) give the same
// skeleton. Single-threaded. Cost: O(N) for the octree's radix sort and the
// labels, plus O(S log S) for S = min(N, sampling.max_working_points) working
// points; raw: O(N log N) plus near O(V log V) for the reduction of V cells.
// Memory: well under 100 bytes per point.
absl::StatusOr<Skeleton> skeletonize(PointCloudView cloud,
                                     const SkeletonizeOptions& options = {},
                                     RunControl* control = nullptr);

}  // namespace ogskel
