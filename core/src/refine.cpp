#include "refine.h"

#include <algorithm>
#include <cmath>

namespace ogskel {

absl::StatusOr<Skeleton> RefineSkeleton(PointCloudView cloud, const Octree& tree,
                                        const ReducedGraph& reduced,
                                        const SkeletonizeOptions& options, RunControl* control) {
  Skeleton sk;
  for (const CellMoments& m : reduced.moments) {
    SkeletonNode n;
    n.position = m.mean;
    n.weight = m.count;
    n.radius = std::sqrt(m.cov[0] + m.cov[3] + m.cov[5]);
    sk.nodes.push_back(n);
  }
  sk.edges = reduced.edges;
  if (options.compute_labels) {
    sk.point_labels.assign(cloud.size, Skeleton::kNoNode);
    for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
      const OctreeLeaf& leaf = tree.leaves[li];
      for (std::uint32_t k = leaf.begin; k < leaf.end; ++k) {
        sk.point_labels[tree.sorted_points[k]] = reduced.vertex_of_input[li];
      }
    }
  }
  return sk;
}

}  // namespace ogskel
