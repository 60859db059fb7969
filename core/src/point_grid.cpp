#include "point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "k_best.h"

namespace ogskel {
namespace {

constexpr std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();

// Bits per axis of a cell's key (Key).
constexpr int kKeyBits = 21;

// The 26 cells around a cell, those sharing a face first, then an edge, then
// only a corner.
constexpr auto kShellOne = [] {
  std::array<std::array<int, 3>, 26> out{};
  int t = 0;
  for (int nonzero = 1; nonzero <= 3; ++nonzero) {
    for (int x = -1; x <= 1; ++x) {
      for (int y = -1; y <= 1; ++y) {
        for (int z = -1; z <= 1; ++z) {
          if ((x != 0) + (y != 0) + (z != 0) == nonzero) out[t++] = {x, y, z};
        }
      }
    }
  }
  return out;
}();

std::uint64_t Hash(std::uint64_t k) {  // splitmix64 finaliser
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}

}  // namespace

std::uint64_t PointGrid::Key(std::int64_t x, std::int64_t y, std::int64_t z) const {
  // kKeyBits per axis: the grid spans at most 2^21 cells a side (the caller's
  // cell size is a spacing, and clouds have under 2^32 points).
  const std::uint64_t m = (std::uint64_t{1} << kKeyBits) - 1;
  return (std::uint64_t(x) & m) | ((std::uint64_t(y) & m) << kKeyBits) | ((std::uint64_t(z) & m) << (2 * kKeyBits));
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
  cell_key_.reserve(cells);
  cell_begin_.reserve(cells + 1);
  for (std::size_t t = 0; t < n;) {
    std::size_t u = t + 1;
    while (u < n && keyed[u].first == keyed[t].first) ++u;
    cell_key_.push_back(keyed[t].first);
    cell_begin_.push_back(static_cast<std::uint32_t>(t));
    std::uint64_t slot = Hash(keyed[t].first) & mask_;
    while (table_key_[slot] != kEmpty) slot = (slot + 1) & mask_;
    table_key_[slot] = keyed[t].first;
    table_begin_[slot] = static_cast<std::uint32_t>(t);
    table_end_[slot] = static_cast<std::uint32_t>(u);
    t = u;
  }
  cell_begin_.push_back(static_cast<std::uint32_t>(n));
  // Every cell's 27 ranges, looked up once: a caller's passes over the cells
  // (the neighbour graph makes two) then share them.
  around_.resize(27 * cells);
  for (std::size_t c = 0; c < cells; ++c) {
    const auto [cx, cy, cz] = Coordinates(c);
    std::size_t t = 27 * c;
    for (std::int64_t z = cz - 1; z <= cz + 1; ++z) {
      for (std::int64_t y = cy - 1; y <= cy + 1; ++y) {
        for (std::int64_t x = cx - 1; x <= cx + 1; ++x) around_[t++] = Cell(x, y, z);
      }
    }
  }
}

std::array<std::int64_t, 3> PointGrid::Coordinates(std::size_t c) const {
  // Key()'s fields back: the grid's coordinates are non-negative and below
  // 2^kKeyBits, so they come back whole.
  const std::uint64_t m = (std::uint64_t{1} << kKeyBits) - 1;
  return {std::int64_t(cell_key_[c] & m), std::int64_t((cell_key_[c] >> kKeyBits) & m),
          std::int64_t((cell_key_[c] >> (2 * kKeyBits)) & m)};
}

void PointGrid::Around(std::size_t c, Block* block) const {
  Block& b = *block;
  const auto [x, y, z] = Coordinates(c);
  b.x = x;
  b.y = y;
  b.z = z;
  for (int t = 0; t < 27; ++t) std::tie(b.begin[t], b.end[t]) = around_[27 * c + t];
  std::size_t total = 0;
  for (int t = 0; t < 27; ++t) total += b.end[t] - b.begin[t];
  b.px.resize(total);
  b.py.resize(total);
  b.pz.resize(total);
  b.id.resize(total);
  // The centre cell first, then shell one from the faces to the corners: a
  // k-nearest scan meets the nearest points early and inserts fewer.
  std::size_t out = 0;
  for (int s = -1; s < 26; ++s) {
    const int cell = s < 0 ? BlockIndex(0, 0, 0) : BlockIndex(kShellOne[s][0], kShellOne[s][1], kShellOne[s][2]);
    for (std::uint32_t u = b.begin[cell]; u < b.end[cell]; ++u, ++out) {
      b.px[out] = ordered_[u][0];
      b.py[out] = ordered_[u][1];
      b.pz[out] = ordered_[u][2];
      b.id[out] = order_[u];
    }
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

bool PointGrid::Nearest(const Point& q, std::size_t k, int max_shells, std::vector<Neighbor>* out,
                        const Block* around) const {
  KBest kbest(k, out);
  const std::vector<Neighbor>& best = *out;
  if (order_.empty() || k == 0) return true;
  const std::int64_t cx = CellOf(q[0], 0), cy = CellOf(q[1], 1), cz = CellOf(q[2], 2);
  const double& worst = kbest.worst();
  auto scan = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    const auto [lo, hi] = CellNear(x, y, z, around);
    for (std::uint32_t t = lo; t < hi; ++t) {
      const Point& p = ordered_[t];
      const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      kbest.Offer(dx * dx + dy * dy + dz * dz, order_[t]);
    }
  };
  // A cell none of whose points can enter the k best is skipped: q's
  // distance to its box is beyond the k-th distance so far.
  auto visit = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    if (kbest.full()) {
      const std::int64_t c[3] = {x, y, z};
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double lo = origin_[a] + double(c[a]) * cell_, hi = lo + cell_;
        const double t = q[a] < lo ? lo - q[a] : q[a] > hi ? q[a] - hi : 0;
        d2 += t * t;
      }
      if (d2 > worst) return;
    }
    scan(x, y, z);
  };
  // Shells of Chebyshev radius R; after shell R every unvisited point is at
  // least R cells away from q. Shell 1 (where most queries end) goes from
  // the cells sharing a face with q's to those sharing only a corner, so the
  // k-th distance shrinks early and more of the far cells are skipped; from
  // the centre of a block, shells 0 and 1 are its gathered points.
  if (InCentre(q, around)) {
    ForGathered(q, *around, [&](double d2, std::uint32_t id) { kbest.Offer(d2, id); });
  } else {
    scan(cx, cy, cz);
    for (const auto& d : kShellOne) visit(cx + d[0], cy + d[1], cz + d[2]);
  }
  if (max_shells >= 0) {  // certain within shell 1 (or 0), or out of points
    const double reach = double(std::min(1, max_shells)) * cell_;
    if (best.size() == k && best.back().first <= reach * reach) return true;
    if (best.size() == order_.size()) return true;
  }
  for (std::int64_t r = 2; r <= max_shells; ++r) {
    for (std::int64_t x = cx - r; x <= cx + r; ++x) {
      for (std::int64_t y = cy - r; y <= cy + r; ++y) {
        const bool edge_xy = x == cx - r || x == cx + r || y == cy - r || y == cy + r;
        if (edge_xy) {
          for (std::int64_t z = cz - r; z <= cz + r; ++z) visit(x, y, z);
        } else {
          visit(x, y, cz - r);
          visit(x, y, cz + r);
        }
      }
    }
    const double reach = double(r) * cell_;
    if (best.size() == k && best.back().first <= reach * reach) return true;
    if (best.size() == order_.size()) return true;
  }
  return false;
}

bool PointGrid::KthNearestDistance2(const Point& q, std::size_t k, int max_shells, double* kth,
                                    const Block* around, std::uint32_t* ids) const {
  // From the centre of a block: the k best of its points by (distance,
  // index), as Nearest orders them, kept sorted in a small array. Certain
  // under Nearest's rule for shell 1.
  constexpr std::size_t kMaxK = 64;
  if (k > 0 && k <= kMaxK && max_shells >= 1 && InCentre(q, around)) {
    Neighbor best[kMaxK];
    std::size_t size = 0;
    ForGathered(q, *around, [&](double d2, std::uint32_t id) {
      const Neighbor cand{d2, id};
      if (size == k && !(cand < best[k - 1])) return;
      std::size_t j = size < k ? size++ : k - 1;
      for (; j > 0 && cand < best[j - 1]; --j) best[j] = best[j - 1];
      best[j] = cand;
    });
    if (size == k && best[k - 1].first <= cell_ * cell_) {
      *kth = best[k - 1].first;
      if (ids) {
        for (std::size_t t = 0; t < k; ++t) ids[t] = best[t].second;
      }
      return true;
    }
  }
  std::vector<Neighbor> nearest;
  if (!Nearest(q, k, max_shells, &nearest, around)) return false;
  *kth = nearest.empty() ? 0 : nearest.back().first;
  if (ids) {
    for (std::size_t t = 0; t < nearest.size(); ++t) ids[t] = nearest[t].second;
  }
  return true;
}

}  // namespace ogskel

namespace ogskel {

void PointGrid::WithinRadius(const Point& q, double r, std::vector<Neighbor>* out, const Block* around) const {
  if (order_.empty()) return;
  const double r2 = r * r;
  const std::int64_t lo[3] = {CellOf(q[0] - r, 0), CellOf(q[1] - r, 1), CellOf(q[2] - r, 2)};
  const std::int64_t hi[3] = {CellOf(q[0] + r, 0), CellOf(q[1] + r, 1), CellOf(q[2] + r, 2)};
  if (InCentre(q, around) && lo[0] >= around->x - 1 && lo[1] >= around->y - 1 && lo[2] >= around->z - 1 &&
      hi[0] <= around->x + 1 && hi[1] <= around->y + 1 && hi[2] <= around->z + 1) {
    // Within the block: its gathered points (the cells beyond r hold none
    // within r).
    ForGathered(q, *around, [&](double d2, std::uint32_t id) {
      if (d2 <= r2) out->push_back({d2, id});
    });
    return;
  }
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const auto [b, e] = CellNear(x, y, z, around);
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
