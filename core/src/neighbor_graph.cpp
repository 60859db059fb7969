#include "ogskel/core/neighbor_graph.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "absl/status/status.h"
#include "inward_normals.h"
#include "kd_tree.h"
#include "point_grid.h"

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

// A grid cell about the distance to the c-th neighbour, from a k-d tree over
// every 16th sample: on a surface the distance to the c-th of those is about
// sqrt(16) = 4 times the full cloud's; 1.6 times that keeps almost every query
// within its 27 cells. Only speed depends on it.
double GridCell(const WorkingPoints& points, std::size_t c) {
  const std::size_t n = points.size();
  std::vector<KdTree::Point> sub;
  for (std::size_t i = 0; i < n; i += 16) sub.push_back(points.position[i]);
  if (sub.size() < 2) {
    double extent = 0;
    for (const auto& p : points.position) {
      for (int a = 0; a < 3; ++a) extent = std::max(extent, std::abs(p[a] - points.position[0][a]));
    }
    return extent > 0 ? extent : 1;
  }
  KdTree tree(sub);
  std::vector<KdTree::Neighbor> found;
  std::vector<double> d;
  const std::size_t step = std::max<std::size_t>(1, sub.size() / 512);
  for (std::size_t t = 0; t < sub.size(); t += step) {
    tree.Nearest(sub[t], std::min(c, sub.size()), &found);
    d.push_back(1.6 * std::sqrt(found.back().first) / 4);
  }
  const double cell = Median(d);
  return cell > 0 ? cell : 1;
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

  // Spacing: the distance to the k-th nearest sample. A uniform grid answers
  // almost every query; the few isolated samples (strays) go to a k-d tree.
  const PointGrid grid(points.position, GridCell(points, k + 1));
  std::unique_ptr<KdTree> tree;  // built on first need
  auto nearest = [&](std::uint32_t i, std::size_t count, const PointGrid::Block* around) {  // itself first
    count = std::min(count, n);
    if (!grid.Nearest(points.position[i], count, 2, &found, around)) {
      if (!tree) tree = std::make_unique<KdTree>(points.position);
      tree->Nearest(points.position[i], count, &found);
    }
  };
  // Queries go cell by cell, so that a cell's points share the lookup of the
  // cells around it (the results do not depend on the order). Each sample's k
  // nearest other samples are kept for the local stray test and for finding
  // the samples whose spacing the strays change.
  constexpr std::uint32_t kNoSample = 0xffffffffu;
  std::vector<double> all_spacing(n, 0);
  std::vector<std::uint32_t> nearest_ids(n * k, kNoSample);  // row i: i's k nearest
  std::vector<std::uint32_t> ids(k + 1);
  PointGrid::Block around;
  for (std::size_t c = 0; c < grid.CellCount(); ++c) {
    if ((c % 1024) == 0 && control && control->cancelled()) return Cancelled();
    grid.Around(c, &around);
    for (auto [it, end] = grid.Points(c); it != end; ++it) {
      const std::uint32_t i = *it;
      // The k + 1 nearest: itself first (or among equals at distance 0).
      const std::size_t count = std::min(k + 1, n);
      double kth2 = 0;
      std::fill(ids.begin(), ids.end(), kNoSample);
      if (!grid.KthNearestDistance2(points.position[i], count, 2, &kth2, &around, ids.data())) {
        nearest(i, count, nullptr);  // not certain on the grid: the k-d tree answers
        kth2 = found.back().first;
        for (std::size_t t = 0; t < found.size(); ++t) ids[t] = found[t].second;
      }
      all_spacing[i] = std::sqrt(kth2);
      g.spacing[i] = all_spacing[i];
      std::size_t t = 0;
      for (std::uint32_t j : ids) {
        if (j != kNoSample && j != i && t < k) nearest_ids[i * k + t++] = j;
      }
    }
  }
  if (options.stray_factor > 0 && n > k + 1) {
    const double median = Median(all_spacing);
    for (std::uint32_t i = 0; i < n; ++i) g.stray[i] = all_spacing[i] > options.stray_factor * median;
  }
  if (options.local_stray_factor > 0 && n > k + 1) {
    // NeighborGraphOptions::local_stray_factor: against the spacings of all
    // samples (as the global test), so marking in place changes no other
    // sample's verdict. With n > k + 1 every row holds k samples.
    std::vector<double> theirs;
    for (std::uint32_t i = 0; i < n; ++i) {
      if (g.stray[i]) continue;
      theirs.clear();
      for (std::size_t t = 0; t < k; ++t) theirs.push_back(all_spacing[nearest_ids[i * k + t]]);
      g.stray[i] = all_spacing[i] > options.local_stray_factor * Median(theirs);
    }
  }
  std::vector<std::uint32_t> kept;  // kept sample ids, ascending
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!g.stray[i]) kept.push_back(i);
    if (g.stray[i]) g.spacing[i] = 0;
  }
  if (kept.empty()) return absl::InvalidArgumentError("every point was dropped as a stray point");
  // Spacing among the kept samples: where strays were among the k nearest, the
  // k-th kept one (a wider query); elsewhere it is the k-th of all.
  for (std::uint32_t i : kept) {
    bool near_stray = false;
    for (std::size_t t = 0; t < k; ++t) {
      const std::uint32_t j = nearest_ids[i * k + t];
      near_stray |= j != kNoSample && g.stray[j];
    }
    if (!near_stray) continue;
    for (std::size_t want = 2 * (k + 1);; want *= 2) {
      nearest(i, want, nullptr);
      std::size_t seen = 0;
      for (const auto& [d2, j] : found) {
        if (j == i || g.stray[j]) continue;
        if (++seen == k) {
          g.spacing[i] = std::sqrt(d2);
          break;
        }
      }
      if (seen == k || found.size() == n) break;
    }
  }
  std::vector<double> kept_spacing;
  for (std::uint32_t i : kept) kept_spacing.push_back(g.spacing[i]);
  g.median_spacing = Median(kept_spacing);
  if (!(g.median_spacing > 0)) {
    // All samples coincide (or nearly): any positive scale keeps them together.
    g.median_spacing = 1;
    for (std::uint32_t i : kept) g.spacing[i] = std::max(g.spacing[i], 1e-300);
  }

  // Edges: d <= radius * max(s_i, s_j). A search of radius radius * s_i from
  // each kept sample finds every pair (from the side with the larger
  // spacing); a pair found from both sides is kept from the lower id's. The
  // squared distance is the same bits from either side, so "j finds i too"
  // is the test j's own search makes.
  struct Pair {
    std::uint32_t i, j;
    float length;
  };
  std::vector<Pair> pairs;
  std::vector<std::uint32_t> degree(n, 0);
  std::vector<PointGrid::Neighbor> near;
  for (std::size_t c = 0; c < grid.CellCount(); ++c) {
    if ((c % 1024) == 0 && control && control->cancelled()) return Cancelled();
    grid.Around(c, &around);
    for (auto [it, end] = grid.Points(c); it != end; ++it) {
      const std::uint32_t i = *it;
      if (g.stray[i]) continue;
      near.clear();
      grid.WithinRadius(points.position[i], options.edge_radius * g.spacing[i], &near, &around);
      for (const auto& [d2, j] : near) {
        if (j == i || g.stray[j]) continue;
        const double rj = options.edge_radius * g.spacing[j];
        if (j < i && d2 <= rj * rj) continue;  // j's search keeps it
        pairs.push_back({i, j, static_cast<float>(std::sqrt(d2))});
        ++degree[i];
        ++degree[j];
      }
    }
  }
  g.offset.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) g.offset[i + 1] = g.offset[i] + degree[i];
  std::vector<std::pair<std::uint32_t, float>> rows(g.offset[n]);  // (neighbour, length)
  std::vector<std::uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
  for (const Pair& e : pairs) {
    rows[fill[e.i]++] = {e.j, e.length};
    rows[fill[e.j]++] = {e.i, e.length};
  }
  // Each row sorted by neighbour: row i of `rows` written, in order of i,
  // into the rows of its neighbours (the graph is symmetric, so row j gets
  // exactly j's neighbours, in ascending order), instead of a sort per row
  // (BuildNeighborGraph's own share of the 1M dragon's run: 3.7 -> 2.8 %).
  g.neighbor.resize(g.offset[n]);
  g.length.resize(g.offset[n]);
  std::copy(g.offset.begin(), g.offset.end() - 1, fill.begin());
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t t = g.offset[i]; t < g.offset[i + 1]; ++t) {
      const auto [j, length] = rows[t];
      g.neighbor[fill[j]] = i;
      g.length[fill[j]++] = length;
    }
  }
  if (control && control->cancelled()) return Cancelled();
  g.normal = TangentNormals(points, g);
  return g;
}

}  // namespace ogskel
