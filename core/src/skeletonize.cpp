// TEMPORARY scaffold while the real implementation lands: one node at the centroid.
#include "ogskel/core/skeletonize.h"

namespace ogskel {

absl::Status ValidateOptions(const SkeletonizeOptions&) { return absl::OkStatus(); }

absl::StatusOr<Skeleton> skeletonize(PointCloudView cloud, const SkeletonizeOptions& options,
                                     RunControl*) {
  if (absl::Status s = ValidatePointCloud(cloud); !s.ok()) return s;
  Skeleton sk;
  SkeletonNode n;
  for (std::size_t i = 0; i < cloud.size; ++i)
    for (int a = 0; a < 3; ++a) n.position[a] += cloud.point(i)[a] / double(cloud.size);
  n.weight = double(cloud.size);
  sk.nodes.push_back(n);
  if (options.compute_labels) sk.point_labels.assign(cloud.size, 0);
  sk.stats.points = cloud.size;
  return sk;
}

}  // namespace ogskel
