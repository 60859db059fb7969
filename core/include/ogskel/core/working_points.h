// ogskel/core/working_points.h: the points the default pipeline works on.
//
// The skeleton's resolution should follow the shape, not the point count: a
// million-point scan of a statue has no more limbs than a 30k-point one. So the
// default pipeline works on a bounded number of samples. A cloud of at most
// `max_working_points` distinct points is used as it is (exact duplicates,
// i.e. points in the same finest octree cell, become one weighted sample). A
// larger one is reduced to at most `reduced_working_points` samples, spread
// over the cloud by point count: runs of consecutive points in Morton order,
// each sample at the centroid of the most populated small octree cell of its
// run (see SampleCloud). Both come from the Morton order of the octree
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
  // Most samples the default pipeline works on: clouds of up to this many
  // distinct points are used whole. Its cost grows with this number, not
  // with N (above it, only the octree's sort and the final labels are per
  // point). It is set above the real-shape suite's largest clouds (one-sided
  // scans of 40-42k points), some of which lost loops when an earlier form of
  // the reduction took them to 40,000 samples (bench/RESULTS.md, sixteenth
  // session). Valid: 64 .. 2^24.
  std::uint32_t max_working_points = 65536;
  // How many samples a cloud of more than max_working_points distinct points
  // is reduced to (at most; never more than max_working_points). Such a
  // cloud has far more points than its skeleton needs. With 40,000 samples
  // the real-shape suite's scans at 300k and 1M points pass 67 and 65 of 77
  // cases (octree-cell centroids: 56 and 51). In the sixteenth session's form
  // of the reduction 65,536 samples passed about as many (63 and 61 against
  // 62 and 61) and took the 1M dragon 1.4 times as long (bench/RESULTS.md).
  // Valid: 64 .. 2^24.
  std::uint32_t reduced_working_points = 40000;
};

// WorkingPoints: samples in Morton order. Sample s stands for the input points
// tree.sorted_points[first[s] .. first[s + 1]).
struct WorkingPoints {
  // Whole clouds: the centroid of the sample's points (its distinct point).
  // Reduced clouds: the centroid of the points of the octree cell of depth
  // `depth` that holds most of them (the first in Morton order of equal ones).
  std::vector<std::array<double, 3>> position;
  std::vector<double> weight;        // number of input points
  std::vector<std::uint32_t> first;  // size() + 1 offsets into sorted_points
  int depth = kMaxOctreeDepth;       // octree level of the cells the positions come from

  std::size_t size() const { return position.size(); }
};

// SampleCloud builds the working points from an octree of the whole cloud
// (any K: only its point order is used). O(N). Errors: Cancelled.
absl::StatusOr<WorkingPoints> SampleCloud(const Octree& tree, PointCloudView cloud,
                                          const SamplingOptions& options, RunControl* control);

}  // namespace ogskel
