// Private: shape statistics of sets of working points (Reeb nodes), used by
// the clean-up passes and the embedding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry.h"
#include "ogskel/core/working_points.h"

namespace ogskel::sample_geometry {

using geometry::Vec3;

// Unweighted centroid of the samples (shape statistics treat samples alike;
// the embedding weights by points).
Vec3 Centroid(const WorkingPoints& points, const std::vector<std::uint32_t>& samples);

// How far the centroid is from the set, relative to its size: the distance
// from the centroid to the nearest sample over the RMS distance to all. About
// 1 for a ring (a tube's cross-section), 0.4 for a half ring, near 0 when two
// rings touch (the centroid lies at the contact). 1 for fewer than 8 samples.
double CentroidGapRatio(const WorkingPoints& points, const std::vector<std::uint32_t>& samples);

// The fewest samples whose shape (spread, depth, circle) is taken as a
// cross-section's: fewer are a scrap of one, a bump of noise or a few stray
// points.
inline constexpr std::size_t kCrossSectionSamples = 16;

// sqrt of the two largest eigenvalues' sum of the covariance: about the radius
// of a tube cross-section. 0 for fewer than 3 samples.
double Spread(const WorkingPoints& points, const std::vector<std::uint32_t>& samples);

// Smallest distance between two sample sets (brute force: sets are slab
// pieces of at most a few thousand samples).
double MinDistance(const WorkingPoints& points, const std::vector<std::uint32_t>& a,
                   const std::vector<std::uint32_t>& b);

// A least-squares circle (Kasa fit) in the best-fit plane of the samples:
// its centre in space (in the plane through the samples' centroid), radius,
// and RMS residual relative to the radius. `fits` is false for fewer than 3
// samples or when no circle fits (collinear samples).
struct Circle {
  bool fits = false;
  Vec3 centre{0, 0, 0};
  double radius = 0;
  double residual = 9;
};
Circle FitCircle(const WorkingPoints& points, const std::vector<std::uint32_t>& samples);

// FitCircle's relative residual; 9 when no circle fits.
double CircleResidual(const WorkingPoints& points, const std::vector<std::uint32_t>& samples);

// Shortest distance between the segments p0-p1 and q0-q1.
double SegmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);

// Distance of q from the line through p0 and p1.
double LineDistance(const Vec3& q, const Vec3& p0, const Vec3& p1);

}  // namespace ogskel::sample_geometry
