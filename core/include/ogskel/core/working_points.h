// ogskel/core/working_points.h: the points the default pipeline works on.
//
// The skeleton's resolution should follow the shape, not the point count: a
// million-point scan of a statue has no more limbs than a 30k-point one. So the
// default pipeline works on at most `max_working_points` samples. Up to that
// many points are used as they are (exact duplicates, i.e. points in the same
// finest octree cell, become one weighted sample). A larger cloud is cut, in
// the Morton order of the octree (octree.h), into exactly that many runs of
// consecutive distinct points, each a sample placed where its middle point is
// (averaged with the run's points within about half a sample spacing of it).
// The samples are then an evenly spread subset of the scan, as if the scanner
// had taken that many points: the same noise per spacing and the same share of
// stray points as a scan of that size. Centroids of octree cells (before,
// bench/RESULTS.md) were not: a noisy shell or stray points fill more cells
// than a thin surface does, so they took the cap (2 % of stray points became
// 12 % of the samples of a 300k-point scan) and left the surface a coarser
// level. Samples are numbered in an order that does not depend on the input
// order.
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
  // Most samples the default pipeline works on; above it a cloud gets exactly
  // this many. Its cost grows with this number, not with N (above it, only
  // the octree's sort, this sampling and the final labels are per point).
  // 40000 resolves the limbs and tunnels of the real-shape suite at 30k-1M
  // points and keeps the 1M-point run at about 0.2 s (bench/RESULTS.md).
  // Valid: 64 .. 2^24.
  std::uint32_t max_working_points = 40000;
};

// WorkingPoints: samples in Morton order. Sample s stands for the input points
// tree.sorted_points[first[s] .. first[s + 1]) (its labels and its weight).
struct WorkingPoints {
  // Centroid of the sample's points that lie in one cell of `depth`, the cell
  // of its middle point.
  std::vector<std::array<double, 3>> position;
  std::vector<double> weight;        // number of input points
  std::vector<std::uint32_t> first;  // size() + 1 offsets into sorted_points
  // Octree level of the cells positions average over: kMaxOctreeDepth under
  // the cap (a point and its duplicates), else one level finer than the
  // deepest with no more cells than samples.
  int depth = kMaxOctreeDepth;

  std::size_t size() const { return position.size(); }
};

// SampleCloud builds the working points from an octree of the whole cloud
// (any K: only its point order is used). O(N). Errors: Cancelled.
absl::StatusOr<WorkingPoints> SampleCloud(const Octree& tree, PointCloudView cloud,
                                          const SamplingOptions& options, RunControl* control);

}  // namespace ogskel
