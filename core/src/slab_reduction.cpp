#include "ogskel/core/slab_reduction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "absl/status/status.h"

namespace ogskel {
namespace {

struct Neighbor {
  std::uint32_t v;
  float length;  // 8-byte entries: the adjacency is the largest array at small K
};

double Distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Compressed adjacency: neighbours of v are entries[offset[v] .. offset[v+1]).
struct Adjacency {
  std::vector<std::uint32_t> offset;
  std::vector<Neighbor> entries;
};

// Dijkstra from `source`, writing distances into `dist` (infinity = not yet
// reached) and the reached vertices into `touched`. Ties broken by vertex id.
// Returns false when cancelled.
bool Dijkstra(const Adjacency& adj, std::uint32_t source, std::vector<double>& dist,
              std::vector<std::uint32_t>& touched, RunControl* control) {
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[source] = 0;
  touched.push_back(source);
  heap.push({0, source});
  std::size_t pops = 0;
  while (!heap.empty()) {
    if ((++pops % 8192) == 0 && control && control->cancelled()) return false;
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[v]) continue;
    for (std::uint32_t k = adj.offset[v]; k < adj.offset[v + 1]; ++k) {
      const Neighbor& n = adj.entries[k];
      const double nd = d + n.length;
      if (nd < dist[n.v]) {
        if (dist[n.v] == std::numeric_limits<double>::infinity()) touched.push_back(n.v);
        dist[n.v] = nd;
        heap.push({nd, n.v});
      }
    }
  }
  return true;
}

}  // namespace

absl::StatusOr<GeodesicField> ComputeGeodesicField(const OctreeGraph& graph,
                                                   const std::vector<double>* scale,
                                                   RunControl* control) {
  const std::size_t n = graph.moments.size();
  Adjacency adj;
  adj.offset.assign(n + 1, 0);
  for (const auto* list : {&graph.edges, &graph.diagonal_edges}) {
    for (const FaceAdjacency& e : *list) {
      ++adj.offset[e.from + 1];
      ++adj.offset[e.to + 1];
    }
  }
  for (std::size_t v = 0; v < n; ++v) adj.offset[v + 1] += adj.offset[v];
  adj.entries.resize(adj.offset[n]);
  {
    std::vector<std::uint32_t> fill(adj.offset.begin(), adj.offset.end() - 1);
    for (const auto* list : {&graph.edges, &graph.diagonal_edges}) {
      for (const FaceAdjacency& e : *list) {
        double len = Distance(graph.moments[e.from].mean, graph.moments[e.to].mean);
        if (scale != nullptr) len /= std::max(1e-300, 0.5 * ((*scale)[e.from] + (*scale)[e.to]));
        adj.entries[fill[e.from]++] = {e.to, static_cast<float>(len)};
        adj.entries[fill[e.to]++] = {e.from, static_cast<float>(len)};
      }
    }
  }
  // Neighbour order by id, so that ties resolve the same way for any edge order.
  for (std::size_t v = 0; v < n; ++v) {
    std::sort(adj.entries.begin() + adj.offset[v], adj.entries.begin() + adj.offset[v + 1],
              [](const Neighbor& a, const Neighbor& b) { return a.v < b.v; });
  }
  GeodesicField field;
  // Point-weighted median leaf width: the scale at which most of the surface
  // is sampled.
  std::vector<std::pair<double, double>> widths;  // (width, points)
  widths.reserve(n);
  double total = 0;
  for (std::size_t v = 0; v < n; ++v) {
    widths.push_back({graph.cell_width[v], graph.moments[v].count});
    total += graph.moments[v].count;
  }
  std::sort(widths.begin(), widths.end());
  field.median_width = widths.empty() ? 1 : widths.back().first;
  for (double acc = 0; const auto& [w, c] : widths) {
    acc += c;
    if (acc >= total / 2) {
      field.median_width = w;
      break;
    }
  }
  // Geodesic distance from an extremity of each component: the vertex
  // farthest from the component's lowest id (a double sweep).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> first(n, kInf);
  field.distance.assign(n, kInf);
  std::vector<std::uint32_t> touched;
  for (std::uint32_t start = 0; start < n; ++start) {
    if (first[start] != kInf) continue;
    if (control && control->cancelled()) {
      return absl::CancelledError("skeletonize cancelled while measuring geodesic distance");
    }
    touched.clear();
    if (!Dijkstra(adj, start, first, touched, control)) {
      return absl::CancelledError("skeletonize cancelled while measuring geodesic distance");
    }
    std::uint32_t far = start;
    for (std::uint32_t v : touched) {
      if (first[v] > first[far] || (first[v] == first[far] && v < far)) far = v;
    }
    touched.clear();
    if (!Dijkstra(adj, far, field.distance, touched, control)) {
      return absl::CancelledError("skeletonize cancelled while measuring geodesic distance");
    }
  }
  return field;
}

namespace {

// The connected pieces of each slab become the reduced vertices; two pieces
// are joined when an edge of the graph joins them.
ReducedGraph PiecesOfSlabs(const OctreeGraph& graph, const std::vector<std::int64_t>& slab_of) {
  const std::size_t n = graph.moments.size();
  // Connected pieces of each slab: union of edges inside one slab.
  std::vector<std::uint32_t> parent(n);
  for (std::uint32_t v = 0; v < n; ++v) parent[v] = v;
  auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto* list : {&graph.edges, &graph.diagonal_edges}) {
    for (const FaceAdjacency& e : *list) {
      if (slab_of[e.from] != slab_of[e.to]) continue;
      const std::uint32_t a = find(e.from), b = find(e.to);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smaller id: deterministic
    }
  }
  ReducedGraph out;
  std::vector<std::uint32_t> index(n, std::numeric_limits<std::uint32_t>::max());
  out.vertex_of_input.resize(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::uint32_t root = find(v);
    if (index[root] == std::numeric_limits<std::uint32_t>::max()) {
      index[root] = static_cast<std::uint32_t>(out.moments.size());
      out.moments.push_back(graph.moments[v]);
    } else {
      out.moments[index[root]] = CellMoments::Merge(out.moments[index[root]], graph.moments[v]);
    }
    out.vertex_of_input[v] = index[root];
  }
  for (const auto* list : {&graph.edges, &graph.diagonal_edges}) {
    for (const FaceAdjacency& e : *list) {
      std::uint32_t a = out.vertex_of_input[e.from], b = out.vertex_of_input[e.to];
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      out.edges.push_back({a, b});
    }
  }
  std::sort(out.edges.begin(), out.edges.end());
  out.edges.erase(std::unique(out.edges.begin(), out.edges.end()), out.edges.end());
  return out;
}

std::vector<std::int64_t> SlabIndex(const std::vector<double>& distance, double slab) {
  std::vector<std::int64_t> slab_of(distance.size());
  for (std::size_t v = 0; v < distance.size(); ++v) {
    slab_of[v] = static_cast<std::int64_t>(std::floor(distance[v] / slab));
  }
  return slab_of;
}

}  // namespace

absl::StatusOr<ReducedGraph> ReduceBySlabs(const OctreeGraph& graph, const SlabOptions& options,
                                           RunControl* control) {
  auto field = ComputeGeodesicField(graph, nullptr, control);
  if (!field.ok()) return field.status();
  ReducedGraph pieces =
      PiecesOfSlabs(graph, SlabIndex(field->distance, options.slab_width * field->median_width));
  if (control && control->cancelled()) {
    return absl::CancelledError("skeletonize cancelled while cutting geodesic slabs");
  }
  if (options.local_slab_width <= 0) return pieces;

  // Second pass: measure geodesic distance in units of the local branch
  // radius (the spread of each first-pass piece), so that thin branches get
  // thin slabs and short twigs are cut off from the piece they leave.
  std::vector<double> scale(graph.moments.size());
  std::vector<double> piece_scale(pieces.moments.size());
  for (std::size_t p = 0; p < pieces.moments.size(); ++p) {
    piece_scale[p] = pieces.moments[p].SpreadAcross();
  }
  const double fallback = field->median_width;
  for (std::size_t v = 0; v < scale.size(); ++v) {
    const double s = piece_scale[pieces.vertex_of_input[v]];
    scale[v] = s > 0 ? s : fallback;
  }
  auto local = ComputeGeodesicField(graph, &scale, control);
  if (!local.ok()) return local.status();
  ReducedGraph out = PiecesOfSlabs(graph, SlabIndex(local->distance, options.local_slab_width));
  if (control && control->cancelled()) {
    return absl::CancelledError("skeletonize cancelled while cutting geodesic slabs");
  }
  return out;
}

}  // namespace ogskel
