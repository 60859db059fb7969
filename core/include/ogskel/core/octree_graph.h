// ogskel/core/octree_graph.h: the octree graph of paper Sec. 2.1.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/run_control.h"

namespace ogskel {

// Direction labels of directed edges (paper Sec. 2.1): the axis unit vector
// from the first cell towards the face-adjacent second one. The reverse edge
// has the opposite label, `label ^ 1`.
enum Label : std::uint8_t { kPosX = 0, kNegX, kPosY, kNegY, kPosZ, kNegZ };
inline constexpr int kLabelCount = 6;
inline constexpr int OppositeLabel(int label) { return label ^ 1; }
inline constexpr int LabelAxis(int label) { return label >> 1; }

// Zeroth, first and second moments of a set of points: enough to evaluate the
// connection criterion and to merge vertices without revisiting the points.
struct CellMoments {
  double count = 0;
  std::array<double, 3> mean{0, 0, 0};
  // Population covariance (1/n), upper triangle: xx, xy, xz, yy, yz, zz.
  std::array<double, 6> cov{0, 0, 0, 0, 0, 0};

  // Variance along unit vector u: u^T Sigma u.
  double VarianceAlong(const std::array<double, 3>& u) const;
  // RMS distance of the points from their centroid, leaving out the
  // direction of least spread: about the branch radius for a cross-section
  // slab of a tube (sqrt of the two larger covariance eigenvalues' sum).
  double SpreadAcross() const;
  // Moments of the union of two disjoint point sets (exact, paper Eq. 3 for
  // the mean).
  static CellMoments Merge(const CellMoments& a, const CellMoments& b);
};

// MomentsOfPoints: the moments of cloud points indices[0 .. count) (two
// passes, mean first, for accuracy far from the origin). count > 0.
CellMoments MomentsOfPoints(PointCloudView cloud, const std::uint32_t* indices, std::size_t count);

// The three terms of Eq. 2.2 for two cells: d1, d2, d12 are the mean squared
// distances of the points of cell 1, cell 2 and their union to the planes
// through O1, O2 and the midpoint O12, all with normal u = (O2 - O1)/|O2 - O1|.
// From moments: d1 = u^T S1 u, d2 = u^T S2 u,
// d12 = (n1 d1 + n2 d2) / (n1 + n2) + |O2 - O1|^2 / 4. O(1).
struct ConnectionTerms {
  double d1 = 0, d2 = 0, d12 = 0;
};
// When O1 == O2 the direction is undefined; `fallback_axis` (0, 1, 2: the
// face normal) is used as u.
ConnectionTerms ComputeConnectionTerms(const CellMoments& a, const CellMoments& b,
                                       int fallback_axis);

// Eq. 2.2: connect iff d12 / 16 <= min(d1, d2). Each of d1, d2 is first raised
// to its floor (BuildOctreeGraph uses (degenerate_floor * the smaller cell
// width)^2, see GraphOptions::degenerate_floor), so that a cell with one
// point or a flat patch perpendicular to u (d = 0) can still connect when its
// points lie close to the neighbour's.
bool ConnectionCriterion(const ConnectionTerms& terms, double floor1, double floor2);

// A candidate edge between two face-adjacent leaves. `label` points from
// `from` to `to`.
struct FaceAdjacency {
  std::uint32_t from = 0, to = 0;
  std::uint8_t label = 0;
};

// FaceAdjacentLeaves lists every pair of leaves sharing a face patch of
// positive area (6-connectivity, different sizes included), each pair once,
// from the smaller (or, for equal sizes, the lower-coordinate) leaf. O(L log L).
std::vector<FaceAdjacency> FaceAdjacentLeaves(const Octree& tree);

struct GraphOptions {
  // Degenerate cells (one point, or points in a plane perpendicular to the
  // edge) have d = 0 in Eq. 2.2 and would never connect. The mean squared
  // distance of a cell is floored at (degenerate_floor * the smaller cell's
  // width)^2; the default 1/sqrt(48) is a quarter of the value for a
  // uniformly filled cell (w^2 / 12). Valid: 0 .. 1 (0 disables the floor).
  double degenerate_floor = 0.144337567;
};

// The octree graph: one vertex per leaf (same index), edges that passed
// Eq. 2.2.
struct OctreeGraph {
  std::vector<CellMoments> moments;  // per vertex; mean = vertex position O
  std::vector<double> cell_width;    // per vertex, input units
  std::vector<FaceAdjacency> edges;
  std::uint64_t candidate_edges = 0;
};

// ComputeLeafMoments gives the moments of each leaf's points (two passes over
// each leaf's points, for accuracy far from the origin). O(N).
absl::StatusOr<std::vector<CellMoments>> ComputeLeafMoments(const Octree& tree,
                                                            PointCloudView cloud,
                                                            RunControl* control);

absl::StatusOr<OctreeGraph> BuildOctreeGraph(const Octree& tree, PointCloudView cloud,
                                             const GraphOptions& options,
                                             RunControl* control);

}  // namespace ogskel
