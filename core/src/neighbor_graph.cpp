#include "ogskel/core/neighbor_graph.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "kd_tree.h"

namespace ogskel {
namespace {

absl::Status Cancelled() {
  return absl::CancelledError("skeletonize cancelled while building the neighbour graph");
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

}  // namespace

absl::StatusOr<NeighborGraph> BuildNeighborGraph(const WorkingPoints& points,
                                                 const NeighborGraphOptions& options,
                                                 RunControl* control) {
  const std::size_t n = points.size();
  NeighborGraph g;
  g.stray.assign(n, 0);
  g.spacing.assign(n, 0);
  const std::size_t k = static_cast<std::size_t>(options.spacing_neighbors);
  std::vector<KdTree::Neighbor> found;

  // One k-d tree pass: the nearest `candidates` samples of each sample give its
  // spacing among all samples (for the stray test) and its candidate
  // neighbours.
  KdTree tree(points.position);
  const std::size_t c = std::min<std::size_t>(static_cast<std::size_t>(options.candidates) + 1, n);
  std::vector<std::uint32_t> cand_offset(n + 1, 0);
  std::vector<std::pair<float, std::uint32_t>> cand;  // (distance, sample)
  cand.reserve(n * (c - 1));
  std::vector<double> all_spacing(n, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    if ((i % 4096) == 0 && control && control->cancelled()) return Cancelled();
    tree.Nearest(points.position[i], c, &found);  // itself first
    all_spacing[i] = std::sqrt(found[std::min(k, found.size() - 1)].first);
    for (const auto& [d2, j] : found) {
      if (j != i) cand.push_back({static_cast<float>(std::sqrt(d2)), j});
    }
    cand_offset[i + 1] = static_cast<std::uint32_t>(cand.size());
  }
  if (options.stray_factor > 0 && n > k + 1) {
    const double median = Median(all_spacing);
    for (std::uint32_t i = 0; i < n; ++i) g.stray[i] = all_spacing[i] > options.stray_factor * median;
  }
  std::vector<std::uint32_t> kept;  // kept sample ids, ascending
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!g.stray[i]) kept.push_back(i);
  }
  if (kept.empty()) return absl::InvalidArgumentError("every point was dropped as a stray point");
  // Spacing among the kept samples: the k-th kept candidate.
  for (std::uint32_t i : kept) {
    std::size_t seen = 0;
    double last = 0;
    for (std::uint32_t e = cand_offset[i]; e < cand_offset[i + 1] && seen < k; ++e) {
      if (g.stray[cand[e].second]) continue;
      last = cand[e].first;
      ++seen;
    }
    g.spacing[i] = last;
  }
  std::vector<double> kept_spacing;
  for (std::uint32_t i : kept) kept_spacing.push_back(g.spacing[i]);
  g.median_spacing = Median(kept_spacing);
  if (!(g.median_spacing > 0)) {
    // All samples coincide (or nearly): any positive scale keeps them together.
    g.median_spacing = 1;
    for (std::uint32_t i : kept) g.spacing[i] = std::max(g.spacing[i], 1e-300);
  }

  // Edges: d <= radius * max(s_i, s_j), from either side's candidates.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::uint32_t i : kept) {
    for (std::uint32_t e = cand_offset[i]; e < cand_offset[i + 1]; ++e) {
      const auto [d, j] = cand[e];
      if (g.stray[j]) continue;
      if (d <= options.edge_radius * std::max(g.spacing[i], g.spacing[j])) {
        edges.push_back({std::min(i, j), std::max(i, j)});
      }
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  g.offset.assign(n + 1, 0);
  for (const auto& [a, b] : edges) {
    ++g.offset[a + 1];
    ++g.offset[b + 1];
  }
  for (std::size_t i = 0; i < n; ++i) g.offset[i + 1] += g.offset[i];
  g.neighbor.resize(g.offset[n]);
  g.length.resize(g.offset[n]);
  std::vector<std::uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
  auto dist = [&](std::uint32_t a, std::uint32_t b) {
    const auto& p = points.position[a];
    const auto& q = points.position[b];
    return static_cast<float>(std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                        (p[2] - q[2]) * (p[2] - q[2])));
  };
  for (const auto& [a, b] : edges) {
    const float len = dist(a, b);
    g.neighbor[fill[a]] = b;
    g.length[fill[a]++] = len;
  }
  for (const auto& [a, b] : edges) {
    const float len = dist(a, b);
    g.neighbor[fill[b]] = a;
    g.length[fill[b]++] = len;
  }
  // Each list holds its (i < j) entries before its (j < i) ones: sort by neighbour.
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t lo = g.offset[i], hi = g.offset[i + 1];
    std::vector<std::pair<std::uint32_t, float>> row;
    row.reserve(hi - lo);
    for (std::uint32_t e = lo; e < hi; ++e) row.push_back({g.neighbor[e], g.length[e]});
    std::sort(row.begin(), row.end());
    for (std::uint32_t e = lo; e < hi; ++e) {
      g.neighbor[e] = row[e - lo].first;
      g.length[e] = row[e - lo].second;
    }
  }
  return g;
}

}  // namespace ogskel
