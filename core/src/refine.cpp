// From the reduced graph to the output skeleton: the embedding of paper
// Sec. 2.3 (weighted centroids, Eq. 3) and, unless raw, the steps beyond the
// paper: removal of outlier components, collapse of small loops, spur removal,
// re-centring on the local axis and smoothing. Radii and labels in all modes.
#include "refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <tuple>

#include "absl/status/status.h"
#include "geometry.h"
#include "ogskel/core/outlier_filter.h"

namespace ogskel {
namespace {

using geometry::Vec3;
constexpr std::uint32_t kNone = Skeleton::kNoNode;

absl::Status Cancelled() {
  return absl::CancelledError("skeletonize cancelled while refining the skeleton");
}

// The skeleton while it is being refined.
struct Work {
  std::vector<CellMoments> moments;  // of the points that place the node
  std::vector<double> weight;        // all points the node stands for
  // Local length scale (about the tube radius): the point-weighted mean of
  // SpreadAcross over the reduced vertices merged into the node. Unlike SpreadAcross
  // of the merged node it does not grow as loops are collapsed, so one
  // collapse cannot enlarge the threshold for the next.
  std::vector<double> scale;
  std::vector<std::array<std::uint32_t, 2>> edges;  // a < b, unique
  std::vector<std::uint32_t> of_reduced;            // reduced vertex -> node, or kNone
  std::vector<char> absorbed;  // reduced vertex only lends its points to a label

  std::size_t size() const { return moments.size(); }
};


std::vector<std::vector<std::uint32_t>> Adjacency(const Work& w) {
  std::vector<std::vector<std::uint32_t>> adj(w.size());
  for (const auto& e : w.edges) {
    adj[e[0]].push_back(e[1]);
    adj[e[1]].push_back(e[0]);
  }
  return adj;
}

// Remaps nodes: target[v] is the new id of v or kNone (dropped). Nodes whose
// `merge[v]` is set pool their moments into the target; the others only add
// their weight (their points are labelled with the target but do not move it).
Work Remap(const Work& w, const std::vector<std::uint32_t>& target,
           const std::vector<char>& merge) {
  std::uint32_t count = 0;
  for (std::uint32_t t : target) {
    if (t != kNone) count = std::max(count, t + 1);
  }
  Work out;
  out.moments.resize(count);
  out.weight.assign(count, 0);
  out.scale.assign(count, 0);
  std::vector<double> placed(count, 0);
  for (std::uint32_t v = 0; v < w.size(); ++v) {
    const std::uint32_t t = target[v];
    if (t == kNone) continue;
    out.weight[t] += w.weight[v];
    if (merge[v]) {
      out.moments[t] = CellMoments::Merge(out.moments[t], w.moments[v]);
      out.scale[t] += w.scale[v] * w.moments[v].count;
      placed[t] += w.moments[v].count;
    }
  }
  for (std::uint32_t t = 0; t < count; ++t) out.scale[t] /= std::max(1.0, placed[t]);
  for (const auto& e : w.edges) {
    std::uint32_t a = target[e[0]], b = target[e[1]];
    if (a == kNone || b == kNone || a == b) continue;
    if (a > b) std::swap(a, b);
    out.edges.push_back({a, b});
  }
  std::sort(out.edges.begin(), out.edges.end());
  out.edges.erase(std::unique(out.edges.begin(), out.edges.end()), out.edges.end());
  out.of_reduced.resize(w.of_reduced.size());
  out.absorbed = w.absorbed;
  for (std::size_t r = 0; r < w.of_reduced.size(); ++r) {
    const std::uint32_t v = w.of_reduced[r];
    out.of_reduced[r] = v == kNone ? kNone : target[v];
    if (v != kNone && !merge[v]) out.absorbed[r] = 1;
  }
  return out;
}

// Connected components of the node graph; component id per node.
std::vector<std::uint32_t> Components(const Work& w, std::uint32_t* count) {
  std::vector<std::uint32_t> parent(w.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& e : w.edges) {
    const std::uint32_t a = find(e[0]), b = find(e[1]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<std::uint32_t> id(w.size(), kNone), comp(w.size());
  *count = 0;
  for (std::uint32_t v = 0; v < w.size(); ++v) {
    const std::uint32_t r = find(v);
    if (id[r] == kNone) id[r] = (*count)++;
    comp[v] = id[r];
  }
  return comp;
}

// Stray points in the air form components of their own: drop every component
// holding less than `fraction` of all points, except the largest one.
Work DropSmallComponents(const Work& w, double fraction) {
  std::uint32_t count = 0;
  const std::vector<std::uint32_t> comp = Components(w, &count);
  std::vector<double> weight(count, 0);
  double total = 0;
  for (std::uint32_t v = 0; v < w.size(); ++v) {
    weight[comp[v]] += w.weight[v];
    total += w.weight[v];
  }
  const std::uint32_t largest =
      static_cast<std::uint32_t>(std::max_element(weight.begin(), weight.end()) - weight.begin());
  std::vector<std::uint32_t> target(w.size(), kNone);
  std::uint32_t next = 0;
  for (std::uint32_t v = 0; v < w.size(); ++v) {
    if (comp[v] == largest || weight[comp[v]] >= fraction * total) target[v] = next++;
  }
  return Remap(w, target, std::vector<char>(w.size(), 1));
}

// Removes edges much longer than the nodes they join are wide, as long as
// their ends stay connected without them. A leaf that holds a few points of
// two separate surfaces (two twig tips in one large, mostly empty cell) joins
// pieces that are far apart; such an edge closes a cycle the shape does not
// have. Longest first; an edge that is a bridge of the graph is kept.
Work RemoveLongCycleEdges(Work w, double factor) {
  std::vector<double> own(w.size());
  for (std::uint32_t v = 0; v < w.size(); ++v) own[v] = w.moments[v].SpreadAcross();
  std::vector<std::pair<double, std::size_t>> long_edges;
  for (std::size_t i = 0; i < w.edges.size(); ++i) {
    const auto [a, b] = w.edges[i];
    const double length = geometry::Distance(w.moments[a].mean, w.moments[b].mean);
    if (length > factor * (own[a] + own[b])) long_edges.push_back({-length, i});
  }
  if (long_edges.empty()) return w;
  std::sort(long_edges.begin(), long_edges.end());
  std::vector<char> removed(w.edges.size(), 0);
  std::vector<std::vector<std::pair<std::uint32_t, std::size_t>>> adj(w.size());
  for (std::size_t i = 0; i < w.edges.size(); ++i) {
    adj[w.edges[i][0]].push_back({w.edges[i][1], i});
    adj[w.edges[i][1]].push_back({w.edges[i][0], i});
  }
  std::vector<std::uint32_t> seen(w.size(), 0), stack;
  std::uint32_t stamp = 0;
  for (const auto& [neg_length, i] : long_edges) {
    const auto [a, b] = w.edges[i];
    removed[i] = 1;
    ++stamp;
    stack.assign(1, a);
    seen[a] = stamp;
    bool connected = false;
    while (!stack.empty() && !connected) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      for (const auto& [n, e] : adj[v]) {
        if (removed[e] || seen[n] == stamp) continue;
        if (n == b) {
          connected = true;
          break;
        }
        seen[n] = stamp;
        stack.push_back(n);
      }
    }
    if (!connected) removed[i] = 0;  // a bridge: the shape needs it
  }
  std::vector<std::array<std::uint32_t, 2>> kept;
  for (std::size_t i = 0; i < w.edges.size(); ++i) {
    if (!removed[i]) kept.push_back(w.edges[i]);
  }
  w.edges = std::move(kept);
  return w;
}

// Joins components whose nearest leaves (by centroid) are at most `gap`
// apart, closest pair first (Kruskal over candidate pairs from a uniform grid
// of cell `gap`). Where Eq. 2.2 fails between two leaves that hold very
// unequal pieces of a thin structure (a line crossing the corner of a small
// leaf), or a scan has a narrow gap, the shape is still one piece.
Work BridgeSmallGaps(Work w, const std::vector<Vec3>& leaf_centroid,
                     const std::vector<std::uint32_t>& leaf_node, double gap) {
  std::uint32_t count = 0;
  const std::vector<std::uint32_t> comp = Components(w, &count);
  if (count < 2 || !(gap > 0)) return w;
  using Key = std::array<std::int64_t, 3>;
  auto key_of = [&](const Vec3& p) {
    return Key{static_cast<std::int64_t>(std::floor(p[0] / gap)),
               static_cast<std::int64_t>(std::floor(p[1] / gap)),
               static_cast<std::int64_t>(std::floor(p[2] / gap))};
  };
  std::vector<std::pair<Key, std::uint32_t>> grid;  // (cell, leaf)
  for (std::uint32_t l = 0; l < leaf_node.size(); ++l) {
    if (leaf_node[l] != kNone) grid.push_back({key_of(leaf_centroid[l]), l});
  }
  std::sort(grid.begin(), grid.end());
  std::vector<std::tuple<double, std::uint32_t, std::uint32_t>> candidates;
  for (const auto& [k, l] : grid) {
    const std::uint32_t cl = comp[leaf_node[l]];
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const Key n{k[0] + dx, k[1] + dy, k[2] + dz};
          auto it = std::lower_bound(grid.begin(), grid.end(), std::make_pair(n, 0u));
          for (; it != grid.end() && it->first == n; ++it) {
            const std::uint32_t m = it->second;
            if (m <= l || comp[leaf_node[m]] == cl) continue;
            const double d = geometry::Distance(leaf_centroid[l], leaf_centroid[m]);
            if (d <= gap) candidates.push_back({d, leaf_node[l], leaf_node[m]});
          }
        }
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<std::uint32_t> parent(count);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& [d, a, b] : candidates) {
    const std::uint32_t ca = find(comp[a]), cb = find(comp[b]);
    if (ca == cb) continue;
    parent[std::max(ca, cb)] = std::min(ca, cb);
    w.edges.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(w.edges.begin(), w.edges.end());
  w.edges.erase(std::unique(w.edges.begin(), w.edges.end()), w.edges.end());
  return w;
}

// Collapses cycles whose perimeter is below `factor` times the local node
// size. Such loops appear where a slab (or the E/V reduction) leaves a
// cross-section in two pieces; a real handle of a tube-like shape is several
// tube diameters around. Each round finds, edge by edge, the shortest other
// path between its ends within the bound, and merges the loop into one node.
absl::StatusOr<Work> CollapseSmallLoops(Work w, double factor, RunControl* control) {
  for (int round = 0; round < 64; ++round) {
    const auto adj = Adjacency(w);
    const std::vector<double>& size = w.scale;
    std::vector<std::uint32_t> parent(w.size());
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<char> used(w.size(), 0);
    std::vector<double> dist(w.size(), std::numeric_limits<double>::infinity());
    std::vector<std::uint32_t> prev(w.size(), kNone), touched;
    bool changed = false;
    for (std::size_t ei = 0; ei < w.edges.size(); ++ei) {
      if ((ei % 256) == 0 && control && control->cancelled()) return Cancelled();
      const auto [a, b] = w.edges[ei];
      if (used[a] || used[b]) continue;
      const double direct = geometry::Distance(w.moments[a].mean, w.moments[b].mean);
      const double bound = factor * std::min(size[a], size[b]) - direct;
      if (bound <= 0) continue;
      // Bounded Dijkstra from a to b that may not take the edge a-b itself.
      using Item = std::pair<double, std::uint32_t>;
      std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
      for (std::uint32_t t : touched) {
        dist[t] = std::numeric_limits<double>::infinity();
        prev[t] = kNone;
      }
      touched.clear();
      dist[a] = 0;
      touched.push_back(a);
      heap.push({0, a});
      bool found = false;
      while (!heap.empty()) {
        const auto [d, v] = heap.top();
        heap.pop();
        if (d > dist[v]) continue;
        if (v == b) {
          found = true;
          break;
        }
        for (std::uint32_t n : adj[v]) {
          if (used[n]) continue;
          if (v == a && n == b) continue;
          const double nd = d + geometry::Distance(w.moments[v].mean, w.moments[n].mean);
          if (nd > bound || nd >= dist[n]) continue;
          if (dist[n] == std::numeric_limits<double>::infinity()) touched.push_back(n);
          dist[n] = nd;
          prev[n] = v;
          heap.push({nd, n});
        }
      }
      if (!found) continue;
      for (std::uint32_t v = b; v != kNone; v = prev[v]) {
        used[v] = 1;
        parent[v] = a;
      }
      changed = true;
    }
    if (!changed) return w;
    std::vector<std::uint32_t> target(w.size(), kNone);
    std::uint32_t next = 0;
    for (std::uint32_t v = 0; v < w.size(); ++v) {
      if (parent[v] == v) target[v] = next++;
    }
    for (std::uint32_t v = 0; v < w.size(); ++v) {
      if (parent[v] != v) target[v] = target[parent[v]];
    }
    w = Remap(w, target, std::vector<char>(w.size(), 1));
  }
  return w;
}

// Removes terminal branches shorter than `factor` times the size of the
// junction they hang from, or holding less than `min_weight_fraction` of the
// mean node weight, until none is left. Their points are labelled with
// the junction but do not move it.
absl::StatusOr<Work> RemoveSpurs(Work w, double factor, double min_weight_fraction,
                                 RunControl* control) {
  for (int round = 0; round < 256; ++round) {
    if (control && control->cancelled()) return Cancelled();
    double mean_weight = 0;
    for (double x : w.weight) mean_weight += x;
    mean_weight /= std::max<std::size_t>(1, w.size());
    const auto adj = Adjacency(w);
    std::vector<std::uint32_t> target(w.size());
    std::iota(target.begin(), target.end(), 0u);
    std::vector<char> merge(w.size(), 1);
    bool changed = false;
    for (std::uint32_t end = 0; end < w.size(); ++end) {
      if (adj[end].size() != 1) continue;
      std::vector<std::uint32_t> path{end};
      double length = 0;
      std::uint32_t prev = end, cur = adj[end][0];
      length += geometry::Distance(w.moments[prev].mean, w.moments[cur].mean);
      while (adj[cur].size() == 2) {
        path.push_back(cur);
        const std::uint32_t next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
        length += geometry::Distance(w.moments[cur].mean, w.moments[next].mean);
        prev = cur;
        cur = next;
      }
      if (adj[cur].size() < 3) continue;  // a bare path: no junction to hang from
      if (target[cur] != cur) continue;   // the junction itself goes this round
      double weight = 0;
      for (std::uint32_t v : path) weight += w.weight[v];
      // Short, or nearly empty: a branch of a few stray points near the
      // surface holds a tiny fraction of what a piece of a real branch holds.
      if (length >= factor * w.scale[cur] && weight >= min_weight_fraction * mean_weight) continue;
      bool taken = false;
      for (std::uint32_t v : path) taken |= target[v] != v;
      if (taken) continue;
      for (std::uint32_t v : path) {
        target[v] = cur;
        merge[v] = 0;
      }
      changed = true;
    }
    if (!changed) return w;
    // Compact ids.
    std::vector<std::uint32_t> id(w.size(), kNone);
    std::uint32_t next = 0;
    for (std::uint32_t v = 0; v < w.size(); ++v) {
      if (target[v] == v) id[v] = next++;
    }
    for (std::uint32_t v = 0; v < w.size(); ++v) target[v] = id[target[v]];
    w = Remap(w, target, merge);
  }
  return w;
}

// Local skeleton direction at a node: along its path for degree 1 and 2,
// else the direction of least spread of its points (a slab's normal).
Vec3 LocalDirection(const Work& w, const std::vector<std::vector<std::uint32_t>>& adj,
                    std::uint32_t v, bool* along_path) {
  *along_path = false;
  const Vec3& p = w.moments[v].mean;
  if (adj[v].size() == 2) {
    const Vec3 d = geometry::Sub(w.moments[adj[v][1]].mean, w.moments[adj[v][0]].mean);
    if (geometry::Norm(d) > 0) {
      *along_path = true;
      return geometry::Normalized(d);
    }
  }
  if (adj[v].size() == 1) {  // from the neighbour outwards
    const Vec3 d = geometry::Sub(p, w.moments[adj[v][0]].mean);
    if (geometry::Norm(d) > 0) {
      *along_path = true;
      return geometry::Normalized(d);
    }
  }
  return geometry::SymmetricEigen(w.moments[v].cov).vectors[0];
}

struct Placement {
  Vec3 position;
  double radius;
};

// Kasa least-squares circle fit in the plane normal to `t` through the
// node's points. A one-sided scan sees half of each tube; the centroid of a
// half circle lies 2r/pi (0.64 r) off the axis, the fitted centre does not.
// Falls back to the centroid when the fit is ill-conditioned or implausible
// (flat patches, junctions).
Placement FitAxis(PointCloudView cloud, const std::vector<std::uint32_t>& points,
                  const CellMoments& m, const Vec3& t, bool recenter) {
  Vec3 e1, e2;
  geometry::OrthonormalBasis(t, &e1, &e2);
  // Normal equations of min sum (x^2 + y^2 + D x + E y + F)^2.
  double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, sxz = 0, syz = 0, sz = 0, rr = 0;
  const double n = double(points.size());
  for (std::uint32_t i : points) {
    const float* p = cloud.point(i);
    const Vec3 q{p[0] - m.mean[0], p[1] - m.mean[1], p[2] - m.mean[2]};
    const double x = geometry::Dot(q, e1), y = geometry::Dot(q, e2), z = x * x + y * y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
    sx += x;
    sy += y;
    sxz += x * z;
    syz += y * z;
    sz += z;
    rr += z;
  }
  Placement out{m.mean, std::sqrt(rr / std::max(1.0, n))};
  if (!recenter || points.size() < 6) return out;
  // Solve [sxx sxy sx; sxy syy sy; sx sy n] [D E F]^T = -[sxz syz sz]^T.
  const double a[3][3] = {{sxx, sxy, sx}, {sxy, syy, sy}, {sx, sy, n}};
  const double b[3] = {-sxz, -syz, -sz};
  auto det3 = [](const double m3[3][3]) {
    return m3[0][0] * (m3[1][1] * m3[2][2] - m3[1][2] * m3[2][1]) -
           m3[0][1] * (m3[1][0] * m3[2][2] - m3[1][2] * m3[2][0]) +
           m3[0][2] * (m3[1][0] * m3[2][1] - m3[1][1] * m3[2][0]);
  };
  const double det = det3(a);
  const double scale = sxx * syy * n;
  if (!(std::abs(det) > 1e-9 * std::abs(scale))) return out;
  double sol[3];
  for (int c = 0; c < 3; ++c) {
    double mc[3][3];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) mc[r][k] = (k == c) ? b[r] : a[r][k];
    }
    sol[c] = det3(mc) / det;
  }
  const double cx = -sol[0] / 2, cy = -sol[1] / 2;
  const double r2 = cx * cx + cy * cy - sol[2];
  if (!(r2 > 0)) return out;
  const double r = std::sqrt(r2);
  const double spread = out.radius;  // RMS distance from the centroid in the plane
  // Plausible: the centre within the circle's own radius of the centroid and
  // the circle not much larger than the points' spread (a nearly straight arc
  // gives a huge, meaningless circle).
  if (std::hypot(cx, cy) > r || r > 2.5 * spread) return out;
  out.position = geometry::Add(m.mean, geometry::Add(geometry::Scale(e1, cx), geometry::Scale(e2, cy)));
  out.radius = r;
  return out;
}

}  // namespace

absl::StatusOr<Skeleton> RefineSkeleton(PointCloudView cloud, const Octree& tree,
                                        const OctreeGraph& graph, const ReducedGraph& reduced,
                                        const SkeletonizeOptions& options, RunControl* control) {
  Work w;
  w.moments = reduced.moments;
  w.weight.resize(w.size());
  w.scale.resize(w.size());
  {
    std::vector<double> own(w.size());
    for (std::size_t v = 0; v < w.size(); ++v) {
      w.weight[v] = w.moments[v].count;
      own[v] = w.scale[v] = w.moments[v].SpreadAcross();
    }
    // A slab cut into pieces has pieces smaller than the tube; the largest
    // size among a vertex and its neighbours is a steadier estimate.
    for (const auto& e : w.edges) {
      w.scale[e[0]] = std::max(w.scale[e[0]], own[e[1]]);
      w.scale[e[1]] = std::max(w.scale[e[1]], own[e[0]]);
    }
  }
  w.edges = reduced.edges;
  w.of_reduced.resize(w.size());
  std::iota(w.of_reduced.begin(), w.of_reduced.end(), 0u);
  w.absorbed.assign(w.size(), 0);

  if (!options.raw) {
    if (options.long_edge_factor > 0) w = RemoveLongCycleEdges(std::move(w), options.long_edge_factor);
    if (options.bridge_gap > 0) {
      std::vector<Vec3> leaf_centroid(graph.moments.size());
      std::vector<std::uint32_t> leaf_node(graph.moments.size());
      for (std::size_t l = 0; l < leaf_centroid.size(); ++l) {
        leaf_centroid[l] = graph.moments[l].mean;
        leaf_node[l] = w.of_reduced[reduced.vertex_of_input[l]];
      }
      w = BridgeSmallGaps(std::move(w), leaf_centroid, leaf_node,
                          options.bridge_gap * MedianLeafWidth(tree));
    }
    if (options.min_component_fraction > 0) w = DropSmallComponents(w, options.min_component_fraction);
    if (control) control->Report(Phase::kRefine, 0.1);
    if (options.loop_collapse > 0) {
      auto collapsed = CollapseSmallLoops(std::move(w), options.loop_collapse, control);
      if (!collapsed.ok()) return collapsed.status();
      w = *std::move(collapsed);
    }
    if (control) control->Report(Phase::kRefine, 0.3);
    if (options.spur_length > 0) {
      auto pruned = RemoveSpurs(std::move(w), options.spur_length, options.spur_min_weight, control);
      if (!pruned.ok()) return pruned.status();
      w = *std::move(pruned);
    }
    if (control) control->Report(Phase::kRefine, 0.5);
  }

  // Points per node (only those that place it), leaf by leaf: O(N).
  const std::size_t nodes = w.size();
  std::vector<std::uint32_t> node_of_leaf(tree.leaves.size(), kNone);
  std::vector<char> leaf_places(tree.leaves.size(), 0);
  std::vector<std::uint32_t> offset(nodes + 1, 0);
  for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
    const std::uint32_t r = reduced.vertex_of_input[li];
    node_of_leaf[li] = w.of_reduced[r];
    leaf_places[li] = !w.absorbed[r];
    if (node_of_leaf[li] != kNone && leaf_places[li]) {
      offset[node_of_leaf[li] + 1] += tree.leaves[li].size();
    }
  }
  for (std::size_t v = 0; v < nodes; ++v) offset[v + 1] += offset[v];
  std::vector<std::uint32_t> members(offset[nodes]);
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
      if (node_of_leaf[li] == kNone || !leaf_places[li]) continue;
      const OctreeLeaf& leaf = tree.leaves[li];
      std::copy(tree.sorted_points.begin() + leaf.begin, tree.sorted_points.begin() + leaf.end,
                members.begin() + fill[node_of_leaf[li]]);
      fill[node_of_leaf[li]] += leaf.size();
    }
  }
  if (control && control->cancelled()) return Cancelled();
  if (control) control->Report(Phase::kRefine, 0.6);

  // Beyond the paper: a node on a branch (degree 1 or 2) stands for a whole
  // slab piece, as long as a cross-section may be slanted (about pi r). Cut it
  // into sub-nodes of about node_spacing along its branch; topology is
  // unchanged, the skeleton follows bends and reaches the tips.
  const auto adj = Adjacency(w);
  const bool refine = !options.raw;
  const double spacing = options.node_spacing * MedianLeafWidth(tree);
  struct Split {
    Vec3 t{1, 0, 0};
    bool along_path = false;
    double smin = 0, bin = 1;
    std::uint32_t bins = 1;
    std::uint32_t first = 0;               // first sub-node id
    std::vector<std::uint32_t> sub_of_bin;  // bin -> sub-node (nearest non-empty)
  };
  std::vector<Split> split(nodes);
  std::uint32_t sub_count = 0;
  for (std::uint32_t v = 0; v < nodes; ++v) {
    Split& sp = split[v];
    sp.t = LocalDirection(w, adj, v, &sp.along_path);
    sp.first = sub_count;
    const std::uint32_t begin = offset[v], end = offset[v + 1];
    const bool cut = refine && spacing > 0 && sp.along_path && end - begin >= 16;
    if (cut) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::uint32_t k = begin; k < end; ++k) {
        const float* p = cloud.point(members[k]);
        const double sv = sp.t[0] * p[0] + sp.t[1] * p[1] + sp.t[2] * p[2];
        lo = std::min(lo, sv);
        hi = std::max(hi, sv);
      }
      sp.bins = static_cast<std::uint32_t>(std::clamp(std::lround((hi - lo) / spacing), 1L, 4096L));
      sp.smin = lo;
      sp.bin = (hi - lo) / sp.bins;
    }
    if (sp.bins == 1) {
      sp.sub_of_bin = {sub_count++};
      continue;
    }
    std::vector<std::uint32_t> filled(sp.bins, 0);
    for (std::uint32_t k = begin; k < end; ++k) {
      const float* p = cloud.point(members[k]);
      const double sv = sp.t[0] * p[0] + sp.t[1] * p[1] + sp.t[2] * p[2];
      ++filled[std::min<std::uint32_t>(sp.bins - 1, std::uint32_t(std::max(0.0, (sv - sp.smin) / sp.bin)))];
    }
    sp.sub_of_bin.assign(sp.bins, kNone);
    for (std::uint32_t i = 0; i < sp.bins; ++i) {
      if (filled[i] >= 4) sp.sub_of_bin[i] = sub_count++;  // a few points at least
    }
    if (sub_count == sp.first) {  // nothing dense enough: keep one node
      sp.bins = 1;
      sp.sub_of_bin = {sub_count++};
      continue;
    }
    // Sparse bins lend their points to the kept bin before them; leading
    // sparse bins to the first kept one.
    std::uint32_t last = sp.first;  // the first kept bin's sub-node
    for (std::uint32_t i = 0; i < sp.bins; ++i) {
      if (sp.sub_of_bin[i] != kNone) last = sp.sub_of_bin[i];
      else sp.sub_of_bin[i] = last;
    }
  }
  auto sub_of_point = [&](std::uint32_t v, std::uint32_t point) {
    const Split& sp = split[v];
    if (sp.bins == 1) return sp.sub_of_bin[0];
    const float* p = cloud.point(point);
    const double sv = sp.t[0] * p[0] + sp.t[1] * p[1] + sp.t[2] * p[2];
    const double x = std::max(0.0, (sv - sp.smin) / sp.bin);
    return sp.sub_of_bin[std::min<std::uint32_t>(sp.bins - 1, static_cast<std::uint32_t>(x))];
  };

  // Moments and members of the sub-nodes.
  std::vector<CellMoments> sub_moments(sub_count);
  std::vector<std::uint32_t> sub_owner(sub_count);
  std::vector<std::vector<std::uint32_t>> sub_points(sub_count);
  for (std::uint32_t v = 0; v < nodes; ++v) {
    for (std::uint32_t k = offset[v]; k < offset[v + 1]; ++k) {
      sub_points[sub_of_point(v, members[k])].push_back(members[k]);
    }
    for (std::uint32_t i = 0; i < split[v].sub_of_bin.size(); ++i) sub_owner[split[v].sub_of_bin[i]] = v;
  }
  for (std::uint32_t sidx = 0; sidx < sub_count; ++sidx) {
    if (sub_points[sidx].empty()) {
      sub_moments[sidx] = w.moments[sub_owner[sidx]];
      continue;
    }
    sub_moments[sidx] = MomentsOfPoints(cloud, sub_points[sidx].data(), sub_points[sidx].size());
  }
  if (control && control->cancelled()) return Cancelled();
  if (control) control->Report(Phase::kRefine, 0.8);

  Skeleton sk;
  // Edges: chains inside cut nodes, and each node edge joins the sub-nodes of
  // its two ends that lie nearest to the other end.
  for (std::uint32_t v = 0; v < nodes; ++v) {
    std::uint32_t prev = kNone;
    for (std::uint32_t sidx : split[v].sub_of_bin) {
      if (prev != kNone && sidx != prev) sk.edges.push_back({std::min(prev, sidx), std::max(prev, sidx)});
      prev = sidx;
    }
  }
  // A cut node's direction runs from its first neighbour to its second (or
  // from its only neighbour outwards), so the first neighbour joins the first
  // sub-node and the second one the last.
  auto end_sub = [&](std::uint32_t v, std::uint32_t towards) {
    const auto& subs = split[v].sub_of_bin;
    if (subs.size() == 1) return subs[0];
    return (adj[v].size() == 2 && adj[v][1] == towards) ? subs.back() : subs.front();
  };
  for (const auto& e : w.edges) {
    const std::uint32_t a = end_sub(e[0], e[1]);
    const std::uint32_t b = end_sub(e[1], e[0]);
    if (a != b) sk.edges.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(sk.edges.begin(), sk.edges.end());
  sk.edges.erase(std::unique(sk.edges.begin(), sk.edges.end()), sk.edges.end());

  // Placement (paper Eq. 3, then re-centring) and radius.
  sk.nodes.resize(sub_count);
  const bool recenter = options.recenter && !options.raw;
  for (std::uint32_t sidx = 0; sidx < sub_count; ++sidx) {
    if ((sidx % 256) == 0 && control && control->cancelled()) return Cancelled();
    const Split& sp = split[sub_owner[sidx]];
    const Placement placed =
        FitAxis(cloud, sub_points[sidx], sub_moments[sidx], sp.t, recenter && sp.along_path);
    sk.nodes[sidx].position = placed.position;
    sk.nodes[sidx].radius = placed.radius;
  }
  if (!options.raw && options.smoothing_iterations > 0) {
    std::vector<std::vector<std::uint32_t>> sadj(sub_count);
    for (const auto& e : sk.edges) {
      sadj[e[0]].push_back(e[1]);
      sadj[e[1]].push_back(e[0]);
    }
    for (int it = 0; it < options.smoothing_iterations; ++it) {
      std::vector<Vec3> next(sub_count);
      for (std::uint32_t v = 0; v < sub_count; ++v) {
        next[v] = sk.nodes[v].position;
        if (sadj[v].size() != 2) continue;  // junctions and ends stay
        const Vec3 mid = geometry::Scale(
            geometry::Add(sk.nodes[sadj[v][0]].position, sk.nodes[sadj[v][1]].position), 0.5);
        next[v] = geometry::Add(geometry::Scale(sk.nodes[v].position, 0.5), geometry::Scale(mid, 0.5));
      }
      for (std::uint32_t v = 0; v < sub_count; ++v) sk.nodes[v].position = next[v];
    }
  }

  // Labels and weights: every point of a kept node, absorbed ones included.
  if (options.compute_labels) sk.point_labels.assign(cloud.size, kNone);
  for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
    const std::uint32_t v = node_of_leaf[li];
    if (v == kNone) continue;
    const OctreeLeaf& leaf = tree.leaves[li];
    for (std::uint32_t k = leaf.begin; k < leaf.end; ++k) {
      const std::uint32_t point = tree.sorted_points[k];
      const std::uint32_t sidx = sub_of_point(v, point);
      sk.nodes[sidx].weight += 1;
      if (options.compute_labels) sk.point_labels[point] = sidx;
    }
  }
  return sk;
}

}  // namespace ogskel
