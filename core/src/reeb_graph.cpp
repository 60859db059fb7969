#include "ogskel/core/reeb_graph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <tuple>

#include "absl/status/status.h"
#include "indexed_heap.h"
#include "union_find.h"

namespace ogskel {
namespace {

// Slab levels are int64; far fewer are ever needed (about one per sample).
constexpr double kMaxLevel = 4611686018427387904.0;  // 2^62

constexpr double kInf = std::numeric_limits<double>::infinity();

absl::Status Cancelled() {
  return absl::CancelledError("skeletonize cancelled while building the Reeb graph");
}

void InsertSorted(std::vector<std::uint32_t>& v, std::uint32_t x) {
  auto it = std::lower_bound(v.begin(), v.end(), x);
  if (it == v.end() || *it != x) v.insert(it, x);
}
void EraseSorted(std::vector<std::uint32_t>& v, std::uint32_t x) {
  auto it = std::lower_bound(v.begin(), v.end(), x);
  if (it != v.end() && *it == x) v.erase(it);
}

// Dijkstra over the neighbour graph from `source`; `dist` must hold infinity
// for unreached samples. Returns false when cancelled.
bool Dijkstra(const NeighborGraph& g, std::uint32_t source, std::vector<double>& dist,
              RunControl* control) {
  IndexedMinHeap<double> heap(g.size());
  dist[source] = 0;
  heap.Push(source, 0);
  std::size_t pops = 0;
  while (!heap.empty()) {
    if ((++pops % 8192) == 0 && control && control->cancelled()) return false;
    const auto [d, v] = heap.Pop();
    for (std::uint32_t e = g.offset[v]; e < g.offset[v + 1]; ++e) {
      const std::uint32_t u = g.neighbor[e];
      const double nd = d + g.length[e];
      if (nd < dist[u]) {
        dist[u] = nd;
        heap.Push(u, nd);
      }
    }
  }
  return true;
}

}  // namespace

std::uint32_t ReebGraph::AddNode(std::vector<std::uint32_t> members, std::int64_t level,
                                 std::vector<std::uint32_t> absorbed) {
  members_.push_back(std::move(members));
  absorbed_.push_back(std::move(absorbed));
  adj_.emplace_back();
  level_.push_back(level);
  alive_.push_back(1);
  return static_cast<std::uint32_t>(members_.size() - 1);
}

void ReebGraph::AddEdge(std::uint32_t a, std::uint32_t b) {
  if (a == b) return;
  InsertSorted(adj_[a], b);
  InsertSorted(adj_[b], a);
}

void ReebGraph::RemoveEdge(std::uint32_t a, std::uint32_t b) {
  EraseSorted(adj_[a], b);
  EraseSorted(adj_[b], a);
}

void ReebGraph::Merge(std::uint32_t a, std::uint32_t b) {
  if (a == b) return;
  members_[a].insert(members_[a].end(), members_[b].begin(), members_[b].end());
  absorbed_[a].insert(absorbed_[a].end(), absorbed_[b].begin(), absorbed_[b].end());
  for (std::uint32_t c : std::vector<std::uint32_t>(adj_[b])) {
    RemoveEdge(b, c);
    if (c != a) AddEdge(a, c);
  }
  members_[b].clear();
  absorbed_[b].clear();
  alive_[b] = 0;
}

void ReebGraph::Remove(std::uint32_t v, std::uint32_t heir) {
  for (std::uint32_t c : std::vector<std::uint32_t>(adj_[v])) RemoveEdge(v, c);
  if (heir != kNone) {
    absorbed_[heir].insert(absorbed_[heir].end(), members_[v].begin(), members_[v].end());
    absorbed_[heir].insert(absorbed_[heir].end(), absorbed_[v].begin(), absorbed_[v].end());
  }
  members_[v].clear();
  absorbed_[v].clear();
  alive_[v] = 0;
}

void ReebGraph::Unabsorb(std::uint32_t v, const std::vector<std::uint32_t>& samples) {
  std::vector<std::uint32_t> gone = samples;
  std::sort(gone.begin(), gone.end());
  auto& a = absorbed_[v];
  a.erase(std::remove_if(a.begin(), a.end(),
                         [&](std::uint32_t s) { return std::binary_search(gone.begin(), gone.end(), s); }),
          a.end());
}

std::vector<std::uint32_t> ReebGraph::Nodes() const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t v = 0; v < alive_.size(); ++v) {
    if (alive_[v]) out.push_back(v);
  }
  return out;
}

std::vector<std::uint32_t> ReebGraph::Branch(std::uint32_t tip) const {
  std::vector<std::uint32_t> chain{tip};
  for (std::uint32_t prev = kNone, x = tip;;) {
    if (x != tip && adj_[x].size() != 2) break;
    std::uint32_t next = kNone;
    for (std::uint32_t u : adj_[x]) {
      if (u != prev) next = u;
    }
    if (next == kNone) break;
    prev = x;
    x = next;
    chain.push_back(x);
  }
  return chain;
}

std::vector<ReebGraph::Loop> ReebGraph::FindLoops() const {
  std::vector<std::uint32_t> order = Nodes();
  auto key = [&](std::uint32_t v) { return std::make_pair(level_[v], v); };
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return key(x) < key(y); });
  UnionFind sets(alive_.size());
  std::vector<Loop> loops;
  // Lower neighbours of v are grouped by their set below v (roots found
  // before v joins any): the first of each group joins v; every other one
  // closes a loop with the first of its own group, to which it was already
  // connected below v.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> groups;  // (root below v, first neighbour)
  for (std::uint32_t v : order) {
    groups.clear();
    for (std::uint32_t d : adj_[v]) {  // ascending ids
      if (!(key(d) < key(v))) continue;
      const std::uint32_t root = sets.Find(d);
      auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == root; });
      if (it == groups.end()) {
        groups.push_back({root, d});
      } else {
        loops.push_back({v, it->second, d});
      }
    }
    for (const auto& g : groups) sets.Union(v, g.second);
  }
  return loops;
}

std::vector<std::uint32_t> ReebGraph::LoopPath(const Loop& loop) const {
  // Best (highest lowest-level, then fewest hops) path from a to b avoiding
  // top and staying below it: a Dijkstra on the pair (-lowest level, hops).
  using Cost = std::pair<std::int64_t, std::uint32_t>;
  using Item = std::tuple<std::int64_t, std::uint32_t, std::uint32_t>;  // cost, node
  const std::int64_t top_level = level_[loop.top];
  std::vector<Cost> best(alive_.size(), {std::numeric_limits<std::int64_t>::max(), 0});
  std::vector<std::uint32_t> prev(alive_.size(), kNone);
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  best[loop.a] = {-level_[loop.a], 0};
  heap.push({-level_[loop.a], 0, loop.a});
  while (!heap.empty()) {
    const auto [neg_low, hops, x] = heap.top();
    heap.pop();
    if (best[x] != Cost{neg_low, hops}) continue;
    if (x == loop.b) break;
    for (std::uint32_t y : adj_[x]) {
      if (y == loop.top || level_[y] > top_level || (level_[y] == top_level && y > loop.top)) continue;
      const Cost cand{std::max(neg_low, -level_[y]), hops + 1};
      if (cand < best[y]) {
        best[y] = cand;
        prev[y] = x;
        heap.push({cand.first, cand.second, y});
      }
    }
  }
  if (loop.a != loop.b && prev[loop.b] == kNone) return {};
  std::vector<std::uint32_t> path;
  for (std::uint32_t x = loop.b; x != kNone; x = prev[x]) path.push_back(x);
  std::reverse(path.begin(), path.end());
  return path;
}

absl::StatusOr<ReebGraph> BuildReebGraph(const WorkingPoints& points, const NeighborGraph& g,
                                         const ReebGraphOptions& options, RunControl* control) {
  const std::size_t n = g.size();
  // Components of the neighbour graph (strays have no edges and are skipped).
  UnionFind comp(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t e = g.offset[i]; e < g.offset[i + 1]; ++e) comp.Union(i, g.neighbor[e]);
  }
  std::vector<double> comp_weight(n, 0);
  double total = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (g.stray[i]) continue;
    comp_weight[comp.Find(i)] += points.weight[i];
    total += points.weight[i];
  }
  // The heaviest component is always kept (the first of equals, by root id):
  // a cloud of many small parts still gets a skeleton.
  std::uint32_t heaviest = ReebGraph::kNone;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (g.stray[i] || comp.Find(i) != i) continue;
    if (heaviest == ReebGraph::kNone || comp_weight[i] > comp_weight[heaviest]) heaviest = i;
  }
  std::vector<char> kept(n, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t root = comp.Find(i);
    kept[i] = !g.stray[i] &&
              (root == heaviest || comp_weight[root] >= options.min_component_fraction * total);
  }
  // Geodesic distance from an extremity of each kept component. The sample
  // farthest from an arbitrary one (the component's first) can lie on the
  // flank of a blob-like part; the sample farthest from that one ends a
  // longest geodesic (one more sweep), so level sets cut the shape across its
  // length.
  std::vector<std::uint32_t> far(n, ReebGraph::kNone);  // per component root: its current source
  for (std::uint32_t i = 0; i < n; ++i) {
    if (kept[i] && comp.Find(i) == i) far[i] = i;
  }
  // The two searches for extremities count hops (breadth-first, no heap): on
  // an evenly sampled surface they pick the same ends as lengths would.
  std::vector<double> dist(n, kInf);
  std::vector<std::uint32_t> queue;
  for (int sweep = 0; sweep < 2; ++sweep) {
    std::fill(dist.begin(), dist.end(), kInf);
    for (std::uint32_t root = 0; root < n; ++root) {
      if (!kept[root] || comp.Find(root) != root) continue;
      queue.assign(1, far[root]);
      dist[far[root]] = 0;
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const std::uint32_t v = queue[head];
        for (std::uint32_t e = g.offset[v]; e < g.offset[v + 1]; ++e) {
          const std::uint32_t u = g.neighbor[e];
          if (dist[u] == kInf) {
            dist[u] = dist[v] + 1;
            queue.push_back(u);
          }
        }
      }
    }
    if (control && control->cancelled()) return Cancelled();
    std::vector<std::uint32_t> next(n, ReebGraph::kNone);
    for (std::uint32_t i = 0; i < n; ++i) {
      if (!kept[i]) continue;
      std::uint32_t& f = next[comp.Find(i)];
      if (f == ReebGraph::kNone || dist[i] > dist[f]) f = i;
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      if (kept[i] && comp.Find(i) == i) far[i] = next[i];
    }
  }
  std::fill(dist.begin(), dist.end(), kInf);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (kept[i] && comp.Find(i) == i && !Dijkstra(g, far[i], dist, control)) return Cancelled();
  }
  bool any = false;
  for (char k : kept) any |= k != 0;
  if (!any) return absl::InvalidArgumentError("no part of the cloud is large enough for a skeleton");

  ReebGraph reeb;
  reeb.slab = options.slab_width * g.median_spacing;
  std::vector<std::int64_t> level(n, -1);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!kept[i]) continue;
    const double slabs = std::floor(dist[i] / reeb.slab + options.slab_phase);
    // Neighbour-graph edge lengths are floats: between points that span most
    // of the float range they overflow, and so do the distances; a tiny
    // spacing under a huge extent overflows the level instead.
    if (!(slabs < kMaxLevel)) {
      return absl::InvalidArgumentError(
          "geodesic distances along the cloud overflow its slab levels: its extent is too large for its "
          "sample spacing (points spanning nearly the whole float range?)");
    }
    level[i] = static_cast<std::int64_t>(slabs);
  }
  // Pieces of each slab.
  UnionFind piece(n);
  for (std::uint32_t r = 0; r < n; ++r) {
    if ((r % 8192) == 0 && control && control->cancelled()) return Cancelled();
    if (!kept[r]) continue;
    const std::uint32_t lo = g.offset[r], hi = g.offset[r + 1];
    for (std::uint32_t e = lo; e < hi; ++e) {
      const std::uint32_t p = g.neighbor[e];
      if (level[p] == level[r]) piece.Union(r, p);
    }
    if (options.gap_fill_straightness <= 0) continue;
    const auto& pos = points.position;
    for (std::uint32_t e = lo; e < hi; ++e) {
      const std::uint32_t p = g.neighbor[e];
      if (level[p] == level[r]) continue;
      for (std::uint32_t f = e + 1; f < hi; ++f) {
        const std::uint32_t q = g.neighbor[f];
        if (level[q] != level[p]) continue;
        const double dx = pos[p][0] - pos[q][0], dy = pos[p][1] - pos[q][1], dz = pos[p][2] - pos[q][2];
        const double pq = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (pq >= options.gap_fill_straightness * (double(g.length[e]) + double(g.length[f]))) {
          piece.Union(p, q);
        }
      }
    }
  }
  std::vector<std::uint32_t> node_of_root(n, ReebGraph::kNone), node_of(n, ReebGraph::kNone);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!kept[i]) continue;
    const std::uint32_t root = piece.Find(i);
    if (node_of_root[root] == ReebGraph::kNone) node_of_root[root] = reeb.AddNode({}, level[i]);
    node_of[i] = node_of_root[root];
  }
  std::vector<std::vector<std::uint32_t>> members(reeb.capacity());
  for (std::uint32_t i = 0; i < n; ++i) {
    if (node_of[i] != ReebGraph::kNone) members[node_of[i]].push_back(i);
  }
  ReebGraph out;
  out.slab = reeb.slab;
  out.slab_phase = options.slab_phase;
  out.distance = std::move(dist);
  for (std::uint32_t v = 0; v < members.size(); ++v) out.AddNode(std::move(members[v]), reeb.level(v));
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (node_of[i] == ReebGraph::kNone) continue;
    for (std::uint32_t e = g.offset[i]; e < g.offset[i + 1]; ++e) {
      const std::uint32_t a = node_of[i], b = node_of[g.neighbor[e]];
      if (b != ReebGraph::kNone && a < b) edges.push_back({a, b});
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  for (const auto& [a, b] : edges) out.AddEdge(a, b);
  return out;
}

}  // namespace ogskel
