// ogskel/core/working_points.h: the points the default pipeline works on.
//
// The skeleton's resolution should follow the shape, not the point count: a
// million-point scan of a statue has no more limbs than a 30k-point one. So the
// default pipeline works on at most `max_working_points` samples. Up to that
// many points are used as they are (exact duplicates, i.e. points in the same
// finest octree cell, become one weighted sample); larger clouds are reduced to
// the centroids of the cells of the deepest octree level that has no more than
// that many non-empty cells. Both come from the Morton order of the octree
// (octree.h), so samples are numbered in an order that does not depend on the
// input order.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/run_control.h"

namespace ogskel {

struct SamplingOptions {
  // Most samples the default pipeline works on. Its cost grows with this
  // number, not with N (above it, only the octree's sort and the final labels
  // are per point). 65536 resolves limbs and tunnels of the real-shape suite
  // at 8k-1M points (bench/RESULTS.md). Valid: 64 .. 2^24.
  std::uint32_t max_working_points = 65536;
};

// WorkingPoints: samples in Morton order. Sample s stands for the input points
// tree.sorted_points[first[s] .. first[s + 1]).
struct WorkingPoints {
  std::vector<std::array<double, 3>> position;  // centroid of the sample's points
  std::vector<double> weight;                   // number of input points
  std::vector<std::uint32_t> first;             // size() + 1 offsets into sorted_points
  int depth = kMaxOctreeDepth;                  // octree level of the sample cells

  std::size_t size() const { return position.size(); }
};

// SampleCloud builds the working points from an octree of the whole cloud
// (any K: only its point order is used). O(N). Errors: Cancelled.
absl::StatusOr<WorkingPoints> SampleCloud(const Octree& tree, PointCloudView cloud,
                                          const SamplingOptions& options, RunControl* control);

}  // namespace ogskel
