// ogskel/core/outlier_filter.h: stray points in the air (beyond the paper).
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/run_control.h"

namespace ogskel {

// MedianLeafWidth: the point-weighted median edge length of the leaves, the
// scale at which most of the surface is sampled. O(L log L).
double MedianLeafWidth(const Octree& tree);

// FindStrayPoints marks points with too few neighbours: the points in a
// point's voxel and its 26 neighbours (voxels of half the median leaf width,
// i.e. one octree level below it) number fewer than `min_neighbors`
// (including the point). A sampled surface has on the order of 2K points in
// such a neighbourhood; a stray point has itself and perhaps a few others.
// The points are already Morton-sorted in the octree, so voxels are runs of
// the sorted order: O(N + V log V). Returns a flag per input point.
absl::StatusOr<std::vector<char>> FindStrayPoints(const Octree& tree, PointCloudView cloud,
                                                  std::uint32_t min_neighbors,
                                                  RunControl* control);

}  // namespace ogskel
