#include "point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ogskel {
namespace {

constexpr std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();

std::uint64_t Hash(std::uint64_t k) {  // splitmix64 finaliser
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}

}  // namespace

std::uint64_t PointGrid::Key(std::int64_t x, std::int64_t y, std::int64_t z) const {
  // 21 bits per axis: the grid spans at most 2^21 cells a side (the caller's
  // cell size is a spacing, and clouds have under 2^32 points).
  const std::uint64_t m = (1u << 21) - 1;
  return (std::uint64_t(x) & m) | ((std::uint64_t(y) & m) << 21) | ((std::uint64_t(z) & m) << 42);
}

PointGrid::PointGrid(const std::vector<Point>& points, double cell)
    : cell_(cell), inv_cell_(1 / cell), origin_{0, 0, 0} {
  const std::size_t n = points.size();
  if (n == 0) return;
  origin_ = points[0];
  for (const Point& p : points) {
    for (int a = 0; a < 3; ++a) origin_[a] = std::min(origin_[a], p[a]);
  }
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Point& p = points[i];
    keyed[i] = {Key(std::int64_t((p[0] - origin_[0]) * inv_cell_), std::int64_t((p[1] - origin_[1]) * inv_cell_),
                    std::int64_t((p[2] - origin_[2]) * inv_cell_)),
                i};
  }
  std::sort(keyed.begin(), keyed.end());
  order_.resize(n);
  ordered_.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    order_[t] = keyed[t].second;
    ordered_[t] = points[keyed[t].second];
  }
  std::size_t cells = 0;
  for (std::size_t t = 0; t < n; ++t) cells += t == 0 || keyed[t].first != keyed[t - 1].first;
  std::size_t size = 16;
  while (size < 2 * cells) size *= 2;
  mask_ = size - 1;
  table_key_.assign(size, kEmpty);
  table_begin_.assign(size, 0);
  table_end_.assign(size, 0);
  for (std::size_t t = 0; t < n;) {
    std::size_t u = t + 1;
    while (u < n && keyed[u].first == keyed[t].first) ++u;
    std::uint64_t slot = Hash(keyed[t].first) & mask_;
    while (table_key_[slot] != kEmpty) slot = (slot + 1) & mask_;
    table_key_[slot] = keyed[t].first;
    table_begin_[slot] = static_cast<std::uint32_t>(t);
    table_end_[slot] = static_cast<std::uint32_t>(u);
    t = u;
  }
}

std::pair<std::uint32_t, std::uint32_t> PointGrid::Cell(std::int64_t x, std::int64_t y, std::int64_t z) const {
  if (x < 0 || y < 0 || z < 0) return {0, 0};
  const std::uint64_t key = Key(x, y, z);
  for (std::uint64_t slot = Hash(key) & mask_;; slot = (slot + 1) & mask_) {
    if (table_key_[slot] == key) return {table_begin_[slot], table_end_[slot]};
    if (table_key_[slot] == kEmpty) return {0, 0};
  }
}

bool PointGrid::Nearest(const Point& q, std::size_t k, int max_shells, std::vector<Neighbor>* out) const {
  std::vector<Neighbor>& best = *out;
  best.clear();
  if (order_.empty() || k == 0) return true;
  const std::int64_t cx = std::int64_t(std::floor((q[0] - origin_[0]) * inv_cell_));
  const std::int64_t cy = std::int64_t(std::floor((q[1] - origin_[1]) * inv_cell_));
  const std::int64_t cz = std::int64_t(std::floor((q[2] - origin_[2]) * inv_cell_));
  double worst = std::numeric_limits<double>::infinity();
  auto scan = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    const auto [lo, hi] = Cell(x, y, z);
    for (std::uint32_t t = lo; t < hi; ++t) {
      const Point& p = ordered_[t];
      const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 > worst) continue;
      const Neighbor cand{d2, order_[t]};
      if (best.size() == k && !(cand < best.back())) continue;
      best.insert(std::upper_bound(best.begin(), best.end(), cand), cand);
      if (best.size() > k) best.pop_back();
      if (best.size() == k) worst = best.back().first;
    }
  };
  // Shells of Chebyshev radius R; after shell R every unvisited point is at
  // least R cells away from q.
  for (std::int64_t r = 0; r <= max_shells; ++r) {
    for (std::int64_t x = cx - r; x <= cx + r; ++x) {
      for (std::int64_t y = cy - r; y <= cy + r; ++y) {
        const bool edge_xy = x == cx - r || x == cx + r || y == cy - r || y == cy + r;
        if (edge_xy) {
          for (std::int64_t z = cz - r; z <= cz + r; ++z) scan(x, y, z);
        } else {
          scan(x, y, cz - r);
          if (r > 0) scan(x, y, cz + r);
        }
      }
    }
    const double reach = double(r) * cell_;
    if (best.size() == k && best.back().first <= reach * reach) return true;
    if (best.size() == order_.size()) return true;
  }
  return false;
}

}  // namespace ogskel

namespace ogskel {

void PointGrid::WithinRadius(const Point& q, double r, std::vector<Neighbor>* out) const {
  if (order_.empty()) return;
  const double r2 = r * r;
  const std::int64_t lo[3] = {std::int64_t(std::floor((q[0] - r - origin_[0]) * inv_cell_)),
                              std::int64_t(std::floor((q[1] - r - origin_[1]) * inv_cell_)),
                              std::int64_t(std::floor((q[2] - r - origin_[2]) * inv_cell_))};
  const std::int64_t hi[3] = {std::int64_t(std::floor((q[0] + r - origin_[0]) * inv_cell_)),
                              std::int64_t(std::floor((q[1] + r - origin_[1]) * inv_cell_)),
                              std::int64_t(std::floor((q[2] + r - origin_[2]) * inv_cell_))};
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const auto [b, e] = Cell(x, y, z);
        for (std::uint32_t t = b; t < e; ++t) {
          const Point& p = ordered_[t];
          const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
          const double d2 = dx * dx + dy * dy + dz * dz;
          if (d2 <= r2) out->push_back({d2, order_[t]});
        }
      }
    }
  }
}

}  // namespace ogskel
