// ogskel/core/octree.h: the adaptive octree of paper Sec. 2.1.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/run_control.h"

namespace ogskel {

inline constexpr int kMaxOctreeDepth = 20;  // 3 bits per level in a 64-bit Morton code

// How cells are split: while a cell holds more than K points and is shallower
// than max_depth (paper Sec. 2.1).
struct OctreeOptions {
  // K, the most points a leaf may hold before it is split. 0 selects the
  // paper's K = ceil(sqrt(N)), which minimises its cost model N^2/K + K N.
  // Valid: 0, or 1 .. 2^31.
  std::uint32_t max_points_per_leaf = 0;
  // Deepest level (root = 0): cells there are not split even when they hold
  // more than K points (duplicated points cannot be separated). Valid: 1 ..
  // kMaxOctreeDepth (Morton codes use 3 bits per level).
  int max_depth = kMaxOctreeDepth;
};

// EffectiveMaxPointsPerLeaf: the K BuildOctree uses for n points.
std::uint32_t EffectiveMaxPointsPerLeaf(const OctreeOptions& options, std::size_t n);

// One non-empty leaf. Its points are sorted_points[begin, end) of the octree.
// The cell is the cube [corner, corner + 2^(kMaxOctreeDepth - depth)) in
// integer grid units of the finest level on every axis.
struct OctreeLeaf {
  std::uint64_t morton = 0;  // Morton code of the cell's first finest-level cell
  std::array<std::uint32_t, 3> corner{0, 0, 0};
  std::uint32_t depth = 0;
  std::uint32_t begin = 0;
  std::uint32_t end = 0;

  std::uint32_t size() const { return end - begin; }
  // Edge length in finest grid units.
  std::uint32_t span() const { return 1u << (kMaxOctreeDepth - depth); }
};

// Octree: the bounding cube, the point order and the leaves in Morton order.
//
// Built with one Morton code per point and one radix sort: O(N) for the sort
// plus O(N log N) for locating split points, instead of the paper's O(N^2/K).
// Points that share a finest cell are ordered by their coordinates, so the
// octree (and everything computed from it) does not depend on input order.
struct Octree {
  std::array<double, 3> origin{0, 0, 0};  // min corner of the bounding cube
  double cube_size = 1;                   // edge length of the root cube (> 0)
  std::vector<std::uint32_t> sorted_points;  // input indices, leaf by leaf
  std::vector<std::uint64_t> sorted_codes;   // finest-level Morton code of each sorted point
  std::vector<OctreeLeaf> leaves;            // in Morton order
  std::uint32_t deepest = 0;

  // Width of one finest-level grid unit in input units.
  double unit() const { return cube_size / double(1u << kMaxOctreeDepth); }
  double cell_width(const OctreeLeaf& leaf) const { return unit() * leaf.span(); }

  // FindLeaf returns the index of the leaf containing the finest-level cell at
  // integer coordinates `cell`, or -1 when that cell is empty or outside.
  // O(log L).
  std::int64_t FindLeaf(const std::array<std::int64_t, 3>& cell) const;
};

// BuildOctree builds the octree of a validated cloud. With `exclude` (one
// flag per point), flagged points are left out: they are in no leaf and do not
// widen the bounding cube. Errors: InvalidArgument when no point is left,
// Cancelled.
absl::StatusOr<Octree> BuildOctree(PointCloudView cloud, const OctreeOptions& options,
                                   RunControl* control,
                                   const std::vector<char>* exclude = nullptr);

// Morton code (bit interleaving, x lowest) of finest-level integer coordinates.
std::uint64_t MortonEncode(std::uint32_t x, std::uint32_t y, std::uint32_t z);

}  // namespace ogskel
