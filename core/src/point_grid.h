// Private: a uniform grid over a copy of some points, for exact
// k-nearest queries when the points are about evenly spaced (a sampled
// surface): a query visits shells of cells around its own until the k-th
// distance is known to be final. Cells are found by open addressing on their
// integer coordinates.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace ogskel {

class PointGrid {
 public:
  using Point = std::array<double, 3>;
  using Neighbor = std::pair<double, std::uint32_t>;  // (squared distance, index)

  // cell > 0: about the distance to the k-th neighbour makes most queries
  // visit 27 cells. The grid keeps its own copy of the positions, in cell
  // order, and each cell's 27 neighbouring ranges (216 bytes a cell). O(n).
  PointGrid(const std::vector<Point>& points, double cell);

  // The 27 cells around one cell (itself and its neighbours sharing a face,
  // edge or corner), looked up once for all queries from the points of that
  // cell: about five points a cell share the 27 hashed lookups (made once
  // per cell when the grid is built). Their points are also gathered into
  // one list, so that a query from the centre cell scans one array instead
  // of 27 ranges (most queries need no other cell).
  struct Block {
    std::int64_t x = 0, y = 0, z = 0;  // the centre cell
    std::uint32_t begin[27] = {}, end[27] = {};
    std::vector<double> px, py, pz;  // the gathered points' coordinates
    std::vector<std::uint32_t> id;   // and ids
  };

  // The number of occupied cells; cell c's points are Points(c) (ids).
  std::size_t CellCount() const { return cell_key_.size(); }
  std::pair<const std::uint32_t*, const std::uint32_t*> Points(std::size_t c) const {
    return {order_.data() + cell_begin_[c], order_.data() + cell_begin_[c + 1]};
  }
  // Fills `block` with cell c's block (its buffers are reused).
  void Around(std::size_t c, Block* block) const;

  // The k nearest points to q, nearest first, ties by index, when they lie
  // within max_shells cells of q's cell; false (and `out` unspecified) when
  // that is not certain (an isolated point: ask a k-d tree). `around`: the
  // block of q's cell, or null.
  bool Nearest(const Point& q, std::size_t k, int max_shells, std::vector<Neighbor>* out,
               const Block* around = nullptr) const;

  // The squared distance to q's k-th nearest point (Nearest(...).back()'s: a
  // sample's spacing), under the same conditions as Nearest; false when that
  // is not certain. `ids`, when not null, receives the k nearest points'
  // indices in Nearest's order (k of them). From the centre of a block the k
  // best are kept in a small array instead of Nearest's vector.
  bool KthNearestDistance2(const Point& q, std::size_t k, int max_shells, double* kth,
                           const Block* around = nullptr, std::uint32_t* ids = nullptr) const;

  // Every point within distance r of q (unsorted), appended to `out` as
  // (squared distance, index). `around`: the block of q's cell, or null.
  void WithinRadius(const Point& q, double r, std::vector<Neighbor>* out, const Block* around = nullptr) const;

 private:
  std::int64_t CellOf(double v, int axis) const {
    return std::int64_t(std::floor((v - origin_[axis]) * inv_cell_));
  }
  // Range of cell (x, y, z), from `around` when it holds it.
  std::pair<std::uint32_t, std::uint32_t> CellNear(std::int64_t x, std::int64_t y, std::int64_t z,
                                                   const Block* around) const {
    if (around) {
      const std::int64_t dx = x - around->x, dy = y - around->y, dz = z - around->z;
      if (dx >= -1 && dx <= 1 && dy >= -1 && dy <= 1 && dz >= -1 && dz <= 1) {
        const int t = BlockIndex(int(dx), int(dy), int(dz));
        return {around->begin[t], around->end[t]};
      }
    }
    return Cell(x, y, z);
  }
  // Where the cell at offset (dx, dy, dz), each -1 .. 1, from a block's
  // centre is in its begin / end (x fastest).
  static constexpr int BlockIndex(int dx, int dy, int dz) { return ((dz + 1) * 3 + dy + 1) * 3 + dx + 1; }
  // The integer coordinates of occupied cell c.
  std::array<std::int64_t, 3> Coordinates(std::size_t c) const;
  // f(squared distance, id) for each of the block's gathered points, in
  // their order. The distances are computed a chunk at a time, in a loop of
  // their own that the compiler vectorises (with f's tests in the same loop
  // it could not: WithinRadius took about 1.4 x as long on the 1M dragon).
  template <typename F>
  static void ForGathered(const Point& q, const Block& around, F&& f) {
    constexpr std::size_t kChunk = 64;
    double d2[kChunk];
    const double *px = around.px.data(), *py = around.py.data(), *pz = around.pz.data();
    const std::size_t size = around.id.size();
    for (std::size_t begin = 0; begin < size; begin += kChunk) {
      const std::size_t count = std::min(kChunk, size - begin);
      for (std::size_t t = 0; t < count; ++t) {
        const double dx = px[begin + t] - q[0], dy = py[begin + t] - q[1], dz = pz[begin + t] - q[2];
        d2[t] = dx * dx + dy * dy + dz * dz;
      }
      for (std::size_t t = 0; t < count; ++t) f(d2[t], around.id[begin + t]);
    }
  }

  // Whether q lies in the centre cell of `around` (then its gathered
  // points are every point within one cell of q).
  bool InCentre(const Point& q, const Block* around) const {
    return around && CellOf(q[0], 0) == around->x && CellOf(q[1], 1) == around->y && CellOf(q[2], 2) == around->z;
  }

  std::uint64_t Key(std::int64_t x, std::int64_t y, std::int64_t z) const;
  // Range of order_ holding cell (x, y, z); empty when there is none.
  std::pair<std::uint32_t, std::uint32_t> Cell(std::int64_t x, std::int64_t y, std::int64_t z) const;

  double cell_, inv_cell_;
  Point origin_;
  std::vector<std::uint32_t> order_;  // point ids, cell by cell
  std::vector<Point> ordered_;        // their positions, for sequential scans
  std::vector<std::uint64_t> cell_key_;     // occupied cells' keys, in order
  std::vector<std::uint32_t> cell_begin_;   // CellCount() + 1 offsets into order_
  // Per cell, the ranges of the 27 cells around it (Block order).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> around_;
  // Open-addressing table: key -> [begin, end) in order_.
  std::vector<std::uint64_t> table_key_;
  std::vector<std::uint32_t> table_begin_, table_end_;
  std::uint64_t mask_ = 0;
};

}  // namespace ogskel
