#include "ogskel/core/octree_graph.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "geometry.h"

namespace ogskel {

double CellMoments::VarianceAlong(const std::array<double, 3>& u) const {
  const auto& c = cov;
  return u[0] * u[0] * c[0] + u[1] * u[1] * c[3] + u[2] * u[2] * c[5] +
         2 * (u[0] * u[1] * c[1] + u[0] * u[2] * c[2] + u[1] * u[2] * c[4]);
}

double CellMoments::SpreadAcross() const {
  const auto eig = geometry::SymmetricEigen(cov);
  return std::sqrt(std::max(0.0, eig.values[1] + eig.values[2]));
}

CellMoments CellMoments::Merge(const CellMoments& a, const CellMoments& b) {
  if (a.count == 0) return b;
  if (b.count == 0) return a;
  CellMoments m;
  m.count = a.count + b.count;
  const double wa = a.count / m.count, wb = b.count / m.count;
  std::array<double, 3> d;
  for (int i = 0; i < 3; ++i) {
    m.mean[i] = wa * a.mean[i] + wb * b.mean[i];
    d[i] = b.mean[i] - a.mean[i];
  }
  // Parallel-axis rule: Sigma = wa Sa + wb Sb + wa wb d d^T.
  const double wab = wa * wb;
  const int idx[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int k = 0; k < 6; ++k) {
    m.cov[k] = wa * a.cov[k] + wb * b.cov[k] + wab * d[idx[k][0]] * d[idx[k][1]];
  }
  return m;
}

ConnectionTerms ComputeConnectionTerms(const CellMoments& a, const CellMoments& b,
                                       int fallback_axis) {
  std::array<double, 3> u{b.mean[0] - a.mean[0], b.mean[1] - a.mean[1], b.mean[2] - a.mean[2]};
  const double dist2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  if (dist2 > 0) {
    const double inv = 1 / std::sqrt(dist2);
    for (double& x : u) x *= inv;
  } else {
    u = {0, 0, 0};
    u[fallback_axis] = 1;
  }
  ConnectionTerms t;
  t.d1 = a.VarianceAlong(u);
  t.d2 = b.VarianceAlong(u);
  t.d12 = (a.count * t.d1 + b.count * t.d2) / (a.count + b.count) + dist2 / 4;
  return t;
}

bool ConnectionCriterion(const ConnectionTerms& terms, double floor1, double floor2) {
  return terms.d12 / 16 <= std::min(std::max(terms.d1, floor1), std::max(terms.d2, floor2));
}

std::vector<FaceAdjacency> FaceAdjacentLeaves(const Octree& tree) {
  std::vector<FaceAdjacency> out;
  out.reserve(tree.leaves.size() * 3);
  for (std::uint32_t i = 0; i < tree.leaves.size(); ++i) {
    const OctreeLeaf& leaf = tree.leaves[i];
    const std::int64_t span = leaf.span();
    for (int label = 0; label < kLabelCount; ++label) {
      const int axis = LabelAxis(label);
      const bool positive = (label & 1) == 0;
      // Probe the finest cell just across this face at the leaf's min corner.
      // A leaf there at least as large as this one is the unique neighbour
      // across the whole face. Smaller leaves across the face find this one
      // from their side, so each pair is listed exactly once.
      std::array<std::int64_t, 3> probe{leaf.corner[0], leaf.corner[1], leaf.corner[2]};
      probe[axis] += positive ? span : -1;
      const std::int64_t j = tree.FindLeaf(probe);
      if (j < 0) continue;
      const OctreeLeaf& other = tree.leaves[j];
      if (other.depth > leaf.depth) continue;                 // listed from the other side
      if (other.depth == leaf.depth && !positive) continue;  // equal sizes: once, from below
      out.push_back({i, static_cast<std::uint32_t>(j), static_cast<std::uint8_t>(label)});
    }
  }
  return out;
}

CellMoments MomentsOfPoints(PointCloudView cloud, const std::uint32_t* indices, std::size_t count) {
  CellMoments m;
  m.count = double(count);
  double s[3] = {0, 0, 0};
  for (std::size_t k = 0; k < count; ++k) {
    const float* p = cloud.point(indices[k]);
    s[0] += p[0];
    s[1] += p[1];
    s[2] += p[2];
  }
  for (int a = 0; a < 3; ++a) m.mean[a] = s[a] / m.count;
  double c[6] = {0, 0, 0, 0, 0, 0};
  for (std::size_t k = 0; k < count; ++k) {
    const float* p = cloud.point(indices[k]);
    const double x = p[0] - m.mean[0], y = p[1] - m.mean[1], z = p[2] - m.mean[2];
    c[0] += x * x;
    c[1] += x * y;
    c[2] += x * z;
    c[3] += y * y;
    c[4] += y * z;
    c[5] += z * z;
  }
  for (int k = 0; k < 6; ++k) m.cov[k] = c[k] / m.count;
  return m;
}

absl::StatusOr<std::vector<CellMoments>> ComputeLeafMoments(const Octree& tree,
                                                            PointCloudView cloud,
                                                            RunControl* control) {
  std::vector<CellMoments> moments(tree.leaves.size());
  for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
    if ((li % 1024) == 0 && control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while computing cell moments");
    }
    const OctreeLeaf& leaf = tree.leaves[li];
    moments[li] = MomentsOfPoints(cloud, tree.sorted_points.data() + leaf.begin, leaf.size());
  }
  return moments;
}

namespace {

// The floor on d in Eq. 2.2, from the smaller of the two cells: a floor from
// the larger one would let a big, sparsely filled cell (a few points of a
// branch tip in a cell that is mostly empty space) connect to anything it
// touches, however far its centroid is from the neighbour's. With the floor
// from the smaller width w, the criterion bounds |O2 - O1| by about 1.15 w.
double FloorFor(const OctreeGraph& graph, const FaceAdjacency& e, double degenerate_floor) {
  const double f = degenerate_floor * std::min(graph.cell_width[e.from], graph.cell_width[e.to]);
  return f * f;
}

}  // namespace

absl::StatusOr<OctreeGraph> BuildOctreeGraph(const Octree& tree, PointCloudView cloud,
                                             const GraphOptions& options,
                                             RunControl* control) {
  OctreeGraph graph;
  auto moments = ComputeLeafMoments(tree, cloud, control);
  if (!moments.ok()) return moments.status();
  graph.moments = *std::move(moments);
  graph.cell_width.resize(tree.leaves.size());
  for (std::size_t i = 0; i < tree.leaves.size(); ++i) {
    graph.cell_width[i] = tree.cell_width(tree.leaves[i]);
  }
  if (control && control->cancelled()) {
    return absl::CancelledError("skeletonize cancelled while building the octree graph");
  }
  std::vector<FaceAdjacency> candidates = FaceAdjacentLeaves(tree);
  graph.candidate_edges = candidates.size();
  graph.edges.reserve(candidates.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if ((k % 16384) == 0 && control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while building the octree graph");
    }
    const FaceAdjacency& e = candidates[k];
    const ConnectionTerms t =
        ComputeConnectionTerms(graph.moments[e.from], graph.moments[e.to], LabelAxis(e.label));
    const double f = FloorFor(graph, e, options.degenerate_floor);
    if (ConnectionCriterion(t, f, f)) graph.edges.push_back(e);
  }
  return graph;
}

}  // namespace ogskel
