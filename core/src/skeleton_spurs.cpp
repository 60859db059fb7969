#include "ogskel/core/skeleton_spurs.h"

#include <algorithm>
#include <tuple>
#include <vector>

#include "geometry.h"

namespace ogskel {

void PruneSkeletonSpurs(const SpurOptions& options, Skeleton* skeleton,
                        const std::vector<std::uint32_t>& deferred_tips) {
  if (options.min_reach <= 0) return;
  Skeleton& sk = *skeleton;
  const std::uint32_t n = static_cast<std::uint32_t>(sk.nodes.size());
  std::vector<bool> deferred(n, false);
  for (std::uint32_t t : deferred_tips) {
    if (t < n) deferred[t] = true;
  }
  std::vector<std::vector<std::uint32_t>> adj(n);
  for (const auto& [a, b] : sk.edges) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  std::vector<bool> removed(n, false);
  std::vector<std::uint32_t> heir(n, Skeleton::kNoNode);  // removed node -> its junction
  for (;;) {
    struct Spur {
      double reach;
      std::uint32_t tip;
      std::vector<std::uint32_t> chain;  // tip .. just before the junction
      std::uint32_t junction;
    };
    std::vector<Spur> spurs;
    for (std::uint32_t t = 0; t < n; ++t) {
      if (removed[t] || adj[t].size() != 1) continue;
      std::vector<std::uint32_t> chain{t};
      std::uint32_t prev = t, x = adj[t][0];
      while (adj[x].size() == 2 && x != t) {
        chain.push_back(x);
        const std::uint32_t next = adj[x][0] == prev ? adj[x][1] : adj[x][0];
        prev = x;
        x = next;
      }
      if (adj[x].size() < 3) continue;  // a path, not a branch
      const double reach = geometry::Distance(sk.nodes[t].position, sk.nodes[x].position);
      const double ball = options.min_reach * sk.nodes[x].radius;
      bool spur = reach < ball;
      if (deferred[t] && !spur) {
        std::vector<double> radii;
        for (std::uint32_t c : chain) radii.push_back(sk.nodes[c].radius);
        std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
        const double width = 2 * radii[radii.size() / 2];
        spur = reach < ball + sk.nodes[t].radius || reach - ball < width;
      }
      if (spur) spurs.push_back({reach, t, std::move(chain), x});
    }
    if (spurs.empty()) break;
    std::sort(spurs.begin(), spurs.end(),
              [](const Spur& a, const Spur& b) { return std::tie(a.reach, a.tip) < std::tie(b.reach, b.tip); });
    std::vector<bool> used(n, false);
    bool pruned = false;
    for (const Spur& s : spurs) {
      const std::uint32_t j = s.junction;
      if (used[j] || adj[j].size() < 3) continue;
      used[j] = true;
      for (std::uint32_t v : s.chain) {
        for (std::uint32_t u : adj[v]) {
          auto& back = adj[u];
          back.erase(std::remove(back.begin(), back.end(), v), back.end());
        }
        adj[v].clear();
        removed[v] = true;
        heir[v] = j;
        sk.nodes[j].weight += sk.nodes[v].weight;
      }
      pruned = true;
    }
    if (!pruned) break;
  }
  // Compact: surviving nodes keep their order.
  std::vector<std::uint32_t> index(n, Skeleton::kNoNode);
  std::vector<SkeletonNode> nodes;
  for (std::uint32_t v = 0; v < n; ++v) {
    if (removed[v]) continue;
    index[v] = static_cast<std::uint32_t>(nodes.size());
    nodes.push_back(sk.nodes[v]);
  }
  if (nodes.size() == n) return;
  // A junction can itself have been removed later (a spur of a spur): follow heirs.
  auto final_index = [&](std::uint32_t v) {
    while (removed[v]) v = heir[v];
    return index[v];
  };
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (std::uint32_t v = 0; v < n; ++v) {
    for (std::uint32_t u : adj[v]) {
      if (v < u) edges.push_back({index[v], index[u]});
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::uint32_t& label : sk.point_labels) {
    if (label != Skeleton::kNoNode) label = final_index(label);
  }
  sk.nodes = std::move(nodes);
  sk.edges = std::move(edges);
}

}  // namespace ogskel
