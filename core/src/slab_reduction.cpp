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
  double length;
};

double Distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Dijkstra from `source` over `adj`, restricted to the vertices already in
// `dist` as infinity; writes distances. Ties broken by vertex id.
void Dijkstra(const std::vector<std::vector<Neighbor>>& adj, std::uint32_t source,
              std::vector<double>& dist, std::vector<std::uint32_t>& touched) {
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[source] = 0;
  touched.push_back(source);
  heap.push({0, source});
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[v]) continue;
    for (const Neighbor& n : adj[v]) {
      const double nd = d + n.length;
      if (nd < dist[n.v]) {
        if (dist[n.v] == std::numeric_limits<double>::infinity()) touched.push_back(n.v);
        dist[n.v] = nd;
        heap.push({nd, n.v});
      }
    }
  }
}

}  // namespace

absl::StatusOr<GeodesicField> ComputeGeodesicField(const OctreeGraph& graph,
                                                   RunControl* control) {
  const std::size_t n = graph.moments.size();
  std::vector<std::vector<Neighbor>> adj(n);
  for (const auto* list : {&graph.edges, &graph.diagonal_edges}) {
    for (const FaceAdjacency& e : *list) {
      const double len = Distance(graph.moments[e.from].mean, graph.moments[e.to].mean);
      adj[e.from].push_back({e.to, len});
      adj[e.to].push_back({e.from, len});
    }
  }
  for (auto& list : adj) {
    std::sort(list.begin(), list.end(),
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
    Dijkstra(adj, start, first, touched);
    std::uint32_t far = start;
    for (std::uint32_t v : touched) {
      if (first[v] > first[far] || (first[v] == first[far] && v < far)) far = v;
    }
    touched.clear();
    Dijkstra(adj, far, field.distance, touched);
  }
  return field;
}

absl::StatusOr<ReducedGraph> ReduceBySlabs(const OctreeGraph& graph, const SlabOptions& options,
                                           RunControl* control) {
  const std::size_t n = graph.moments.size();
  auto field = ComputeGeodesicField(graph, control);
  if (!field.ok()) return field.status();

  const double slab = options.slab_width * field->median_width;
  std::vector<std::int64_t> slab_of(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    slab_of[v] = static_cast<std::int64_t>(std::floor(field->distance[v] / slab));
  }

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
  if (control && control->cancelled()) {
    return absl::CancelledError("skeletonize cancelled while cutting geodesic slabs");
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

}  // namespace ogskel
