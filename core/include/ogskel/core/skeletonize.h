// ogskel/core/skeletonize.h: the one-call entry point of the core.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/skeleton.h"

namespace ogskel {

// Options of one run. Defaults are the recommended settings; `raw = true`
// gives the paper's plain output (octree graph reduced by E/V-connections,
// nodes at weighted centroids) with none of the steps beyond the paper.
struct SkeletonizeOptions {
  // K, the most points a leaf may hold before it is split (paper Sec. 2.1).
  // 0 selects the paper's K = ceil(sqrt(N)). Valid: 0, or 1 .. 2^31.
  std::uint32_t max_points_per_leaf = 0;

  // Deepest octree level (root = 0). Cells at this depth are not split even
  // when they hold more than K points (duplicated points cannot be separated).
  // Valid: 1 .. 20 (Morton codes use 3 bits per level).
  int max_depth = 20;

  // Degenerate cells (one point, or points in a plane perpendicular to the
  // edge) have d = 0 in Eq. 2.2 and would never connect. The mean squared
  // distance of a cell is floored at (degenerate_floor * cell width)^2; the
  // default 1/sqrt(48) is a quarter of the value for a uniformly filled cell
  // (w^2 / 12). Valid: 0 .. 1 (0 disables the floor).
  double degenerate_floor = 0.144337567;

  // How the octree graph is reduced to a 1-D skeleton.
  //   kGeodesicSlabs (default): level sets of geodesic distance on the octree
  //     graph (see slab_reduction.h for why this replaces the paper's step).
  //   kEVPairs: the paper's E- and V-connections (Sec. 2.2); always used when raw.
  enum class Reduction { kGeodesicSlabs, kEVPairs };
  Reduction reduction = Reduction::kGeodesicSlabs;

  // Slab thickness for kGeodesicSlabs, in point-weighted median leaf widths
  // (see SlabOptions). Valid: 0.25 .. 100.
  double slab_width = 5.0;

  // Second slab pass for kGeodesicSlabs, in local branch radii (see
  // SlabOptions::local_slab_width); 0 disables. Valid: 0 .. 100.
  double local_slab_width = 2.0;

  // The paper's plain output only: no re-centring, clean-up or smoothing.
  // Radii and labels are still computed when asked for.
  bool raw = false;

  // Beyond the paper: re-centre each node on the local axis, estimated by a
  // least-squares circle fit of its points in the plane normal to the local
  // skeleton direction. Fixes one-sided scans, where the centroid of a cell's
  // points lies about 0.6 radius off the axis. Ignored when raw.
  bool recenter = true;

  // Beyond the paper: drop stray points before building the graph: points
  // with fewer than stray_min_neighbors points (themselves included) in their
  // neighbourhood of 3x3x3 voxels of half the median leaf width. 0 selects
  // max(4, K / 8). Stray points get no label (Skeleton::kNoNode). Ignored
  // when raw.
  bool remove_stray_points = true;
  std::uint32_t stray_min_neighbors = 0;

  // Beyond the paper: remove terminal branches (spurs) whose length is below
  // spur_length times the radius at the junction they hang from, repeated until
  // none is left. 0 disables. Ignored when raw.
  double spur_length = 1.5;
  // Also remove terminal branches holding less than this fraction of the mean
  // node weight, whatever their length (a few stray points near the surface).
  // Valid: 0 .. 1.
  double spur_min_weight = 0.05;

  // Beyond the paper: join components whose nearest nodes are at most
  // bridge_gap point-weighted median leaf widths apart (Eq. 2.2 can fail
  // between two leaves holding very unequal pieces of a thin structure, and
  // scans have narrow gaps). 0 disables. Ignored when raw. Valid: 0 .. 100.
  double bridge_gap = 2.0;

  // Beyond the paper: remove connected components holding less than this
  // fraction of the points (stray points in the air). 0 disables. Ignored when
  // raw. Valid: 0 .. 1.
  double min_component_fraction = 0.02;

  // Beyond the paper: remove edges longer than long_edge_factor times the sum
  // of the spreads of the two nodes they join, when that leaves their ends
  // connected (a leaf straddling two separate surfaces joins far-apart
  // pieces). 0 disables. Ignored when raw.
  double long_edge_factor = 2.0;

  // Beyond the paper: collapse cycles of the reduced graph whose perimeter is
  // below loop_collapse times the mean radius of their nodes; such tiny loops
  // are left by the reduction around a cross-section, not holes of the shape.
  // 0 disables. Ignored when raw.
  double loop_collapse = 8.0;

  // Beyond the paper: nodes on branches are cut into sub-nodes about this far
  // apart along the branch, in point-weighted median leaf widths (a slab piece
  // is several of them long). 0 keeps one node per piece. Ignored when raw.
  double node_spacing = 1.0;

  // Beyond the paper: Laplacian smoothing iterations of node positions along
  // the skeleton (junctions and endpoints stay). 0 disables. Ignored when raw.
  int smoothing_iterations = 0;

  // Fill Skeleton::point_labels (one node index per input point).
  bool compute_labels = false;
};

// ValidateOptions returns InvalidArgument naming the first option out of range.
absl::Status ValidateOptions(const SkeletonizeOptions& options);

// skeletonize computes the Octree-graph curve skeleton of `cloud`.
//
// Errors: InvalidArgument for an empty cloud, a NaN/Inf coordinate (with the
// first bad index) or an option out of range; Cancelled when `control` was
// cancelled (checked in every long loop: a cancelled run returns within
// milliseconds). Degenerate valid input (one point, all points equal, collinear
// or coplanar points) gives a small valid skeleton. `control` may be null.
//
// Deterministic: the same points (in any order, from any thread) give the same
// skeleton. Single-threaded; cost O(N log N) for the octree plus near
// O(V log V) for the reduction of V cells. Memory: well under 100 bytes per
// point.
absl::StatusOr<Skeleton> skeletonize(PointCloudView cloud,
                                     const SkeletonizeOptions& options = {},
                                     RunControl* control = nullptr);

}  // namespace ogskel
