// Private: from the reduced graph to the output skeleton (embedding, paper
// Sec. 2.3, and the steps beyond the paper).
#pragma once

#include "absl/status/statusor.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/octree_graph.h"
#include "ogskel/core/reduction.h"
#include "ogskel/core/skeletonize.h"

namespace ogskel {

absl::StatusOr<Skeleton> RefineSkeleton(PointCloudView cloud, const Octree& tree,
                                        const OctreeGraph& graph, const ReducedGraph& reduced,
                                        const SkeletonizeOptions& options, RunControl* control);

}  // namespace ogskel
