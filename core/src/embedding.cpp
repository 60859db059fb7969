#include "ogskel/core/embedding.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "geometry.h"
#include "kd_tree.h"
#include "winding.h"

namespace ogskel {
namespace {

using geometry::Vec3;
constexpr std::uint32_t kNone = Skeleton::kNoNode;

absl::Status Cancelled() {
  return absl::CancelledError("skeletonize cancelled while embedding the skeleton");
}

// Point-weighted moments of a set of samples.
CellMoments MomentsOfSamples(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  CellMoments m;
  for (std::uint32_t s : samples) {
    CellMoments one;
    one.count = points.weight[s];
    one.mean = points.position[s];
    m = CellMoments::Merge(m, one);
  }
  return m;
}

}  // namespace

absl::StatusOr<Skeleton> EmbedReebGraph(PointCloudView cloud, const Octree& tree,
                                        const WorkingPoints& points, const NeighborGraph& graph,
                                        const ReebGraph& reeb, const EmbeddingOptions& options,
                                        bool compute_labels, RunControl* control) {
  Skeleton sk;
  const std::vector<std::uint32_t> nodes = reeb.Nodes();
  std::vector<std::uint32_t> index(reeb.capacity(), kNone);
  std::vector<std::uint32_t> node_of_sample(points.size(), kNone);  // placing samples only
  std::vector<std::uint32_t> label_of_sample(points.size(), kNone);
  for (std::uint32_t v : nodes) {
    index[v] = static_cast<std::uint32_t>(sk.nodes.size());
    const CellMoments m = MomentsOfSamples(points, reeb.members(v));
    SkeletonNode node;
    node.position = m.mean;
    node.radius = m.count > 0 ? m.SpreadAcross() : 0;
    for (std::uint32_t s : reeb.members(v)) {
      node.weight += points.weight[s];
      node_of_sample[s] = label_of_sample[s] = index[v];
    }
    for (std::uint32_t s : reeb.absorbed(v)) {
      node.weight += points.weight[s];
      label_of_sample[s] = index[v];
    }
    sk.nodes.push_back(node);
  }
  if (options.medial_nodes && !nodes.empty()) {
    const std::vector<Vec3> inward = InwardNormals(points, graph, reeb);
    const WindingNumber winding(points, graph, inward);
    std::vector<double> w;
    for (std::uint32_t v : nodes) w.push_back(winding.At(sk.nodes[index[v]].position));
    std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
    const double inside = 0.5 * std::clamp(w[w.size() / 2], 0.25, 1.0);
    std::vector<KdTree::Point> kept;
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      if (!graph.stray[s]) kept.push_back(points.position[s]);
    }
    const KdTree surface(kept);
    for (std::uint32_t v : nodes) {
      const auto& mem = reeb.members(v);
      if (mem.size() < 16) continue;
      Vec3 lo = points.position[mem[0]], hi = lo;
      for (std::uint32_t s : mem) {
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], points.position[s][a]);
          hi[a] = std::max(hi[a], points.position[s][a]);
        }
      }
      Vec3& best = sk.nodes[index[v]].position;
      double best_d = std::sqrt(surface.NearestOne(best, kNone).first);
      // A 5 x 5 x 5 grid over the box, then a 3 x 3 x 3 one around its best
      // point at a fifth of the step.
      constexpr int kSteps = 5;
      Vec3 step;
      for (int a = 0; a < 3; ++a) step[a] = (hi[a] - lo[a]) / kSteps;
      Vec3 centre{lo[0] + 2.5 * step[0], lo[1] + 2.5 * step[1], lo[2] + 2.5 * step[2]};
      for (int round = 0; round < 2; ++round) {
        const int half = round == 0 ? 2 : 1;
        Vec3 next = best;
        for (int i = -half; i <= half; ++i) {
          for (int j = -half; j <= half; ++j) {
            for (int k = -half; k <= half; ++k) {
              const Vec3 q{centre[0] + i * step[0], centre[1] + j * step[1], centre[2] + k * step[2]};
              const double d = std::sqrt(surface.NearestOne(q, kNone).first);
              if (d > best_d && winding.At(q) >= inside) {
                best_d = d;
                next = q;
              }
            }
          }
        }
        best = next;
        centre = best;
        step = geometry::Scale(step, 1.0 / kSteps);
      }
    }
  }
  if (control && control->cancelled()) return Cancelled();
  // Edges, each through the centroid of the samples where the two pieces meet.
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (std::uint32_t v : nodes) {
    for (std::uint32_t u : reeb.neighbors(v)) {
      if (v < u) edges.push_back({index[v], index[u]});
    }
  }
  std::sort(edges.begin(), edges.end());
  if (!options.boundary_nodes) {
    sk.edges = std::move(edges);
  } else {
    // Boundary samples of each edge: ends of neighbour-graph edges between the
    // two pieces, gathered in one pass.
    std::vector<std::vector<std::uint32_t>> boundary(edges.size());
    auto edge_id = [&](std::uint32_t a, std::uint32_t b) -> std::int64_t {
      const std::array<std::uint32_t, 2> key{std::min(a, b), std::max(a, b)};
      auto it = std::lower_bound(edges.begin(), edges.end(), key);
      return it != edges.end() && *it == key ? it - edges.begin() : -1;
    };
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      const std::uint32_t a = node_of_sample[s];
      if (a == kNone) continue;
      for (std::uint32_t e = graph.offset[s]; e < graph.offset[s + 1]; ++e) {
        const std::uint32_t b = node_of_sample[graph.neighbor[e]];
        if (b == kNone || b == a) continue;
        const std::int64_t id = edge_id(a, b);
        if (id >= 0) boundary[id].push_back(s);
      }
    }
    for (std::size_t k = 0; k < edges.size(); ++k) {
      std::vector<std::uint32_t>& b = boundary[k];
      std::sort(b.begin(), b.end());
      b.erase(std::unique(b.begin(), b.end()), b.end());
      if (b.empty()) {
        sk.edges.push_back(edges[k]);
        continue;
      }
      const CellMoments m = MomentsOfSamples(points, b);
      SkeletonNode mid;
      mid.position = m.mean;
      mid.radius = std::sqrt(std::max(0.0, m.cov[0] + m.cov[3] + m.cov[5]));
      const auto id = static_cast<std::uint32_t>(sk.nodes.size());
      sk.nodes.push_back(mid);
      sk.edges.push_back({edges[k][0], id});
      sk.edges.push_back({edges[k][1], id});
    }
    std::sort(sk.edges.begin(), sk.edges.end());
  }
  if (compute_labels) {
    sk.point_labels.assign(cloud.size, kNone);
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      if (label_of_sample[s] == kNone) continue;
      for (std::uint32_t k = points.first[s]; k < points.first[s + 1]; ++k) {
        sk.point_labels[tree.sorted_points[k]] = label_of_sample[s];
      }
    }
  }
  return sk;
}

absl::StatusOr<Skeleton> EmbedReducedGraph(PointCloudView cloud, const Octree& tree,
                                           const ReducedGraph& reduced, bool compute_labels,
                                           RunControl* control) {
  Skeleton sk;
  sk.nodes.resize(reduced.moments.size());
  for (std::size_t v = 0; v < reduced.moments.size(); ++v) {
    const CellMoments& m = reduced.moments[v];
    sk.nodes[v].position = m.mean;
    sk.nodes[v].weight = m.count;
    sk.nodes[v].radius = m.SpreadAcross();
  }
  sk.edges = reduced.edges;
  if (control && control->cancelled()) return Cancelled();
  if (compute_labels) {
    sk.point_labels.assign(cloud.size, kNone);
    for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
      const OctreeLeaf& leaf = tree.leaves[li];
      for (std::uint32_t k = leaf.begin; k < leaf.end; ++k) {
        sk.point_labels[tree.sorted_points[k]] = reduced.vertex_of_input[li];
      }
    }
  }
  return sk;
}

}  // namespace ogskel
