// Private: a uniform grid over a copy of some points, for exact
// k-nearest queries when the points are about evenly spaced (a sampled
// surface): a query visits shells of cells around its own until the k-th
// distance is known to be final. Cells are found by open addressing on their
// integer coordinates.
#pragma once

#include <array>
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
  // order. O(n).
  PointGrid(const std::vector<Point>& points, double cell);

  // The k nearest points to q, nearest first, ties by index, when they lie
  // within max_shells cells of q's cell; false (and `out` unspecified) when
  // that is not certain (an isolated point: ask a k-d tree).
  bool Nearest(const Point& q, std::size_t k, int max_shells, std::vector<Neighbor>* out) const;

  // Every point within distance r of q (unsorted), appended to `out` as
  // (squared distance, index).
  void WithinRadius(const Point& q, double r, std::vector<Neighbor>* out) const;

 private:
  std::uint64_t Key(std::int64_t x, std::int64_t y, std::int64_t z) const;
  // Range of order_ holding cell (x, y, z); empty when there is none.
  std::pair<std::uint32_t, std::uint32_t> Cell(std::int64_t x, std::int64_t y, std::int64_t z) const;

  double cell_, inv_cell_;
  Point origin_;
  std::vector<std::uint32_t> order_;  // point ids, cell by cell
  std::vector<Point> ordered_;        // their positions, for sequential scans
  // Open-addressing table: key -> [begin, end) in order_.
  std::vector<std::uint64_t> table_key_;
  std::vector<std::uint32_t> table_begin_, table_end_;
  std::uint64_t mask_ = 0;
};

}  // namespace ogskel
