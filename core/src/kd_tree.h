// Private: a static 3-d tree over a copy of some points, for k-nearest and
// nearest-point queries.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace ogskel {

class KdTree {
 public:
  using Point = std::array<double, 3>;
  // (squared distance, index), sorted by distance then index.
  using Neighbor = std::pair<double, std::uint32_t>;

  // The tree keeps its own copy of the points. O(n log n).
  explicit KdTree(const std::vector<Point>& points);

  // The k nearest points to q (fewer when there are fewer points), nearest
  // first, ties by index: deterministic for any build. `out` is overwritten.
  void Nearest(const Point& q, std::size_t k, std::vector<Neighbor>* out) const;

  // The nearest point to q other than `exclude` (pass UINT32_MAX to exclude
  // none); {infinity, UINT32_MAX} for an empty tree.
  Neighbor NearestOne(const Point& q, std::uint32_t exclude) const;

  // Whether some point lies within distance r of q (sqrt(|p - q|^2) <= r,
  // so that it agrees with sqrt(NearestOne(q).first) <= r). Stops at the
  // first one found and looks only where one could be: a cheap answer to
  // "is q deeper than r?" before a NearestOne.
  bool AnyWithin(const Point& q, double r) const;

 private:
  struct Node {
    std::uint32_t begin, end;  // range of order_
    std::uint32_t left = 0, right = 0;  // children (0: leaf)
    int axis = 0;
    double split = 0;
    std::array<double, 3> lo, hi;  // bounding box of the range
  };
  struct Entry {  // a point and its index, as the build partitions them
    Point p;
    std::uint32_t index;
  };
  std::uint32_t Build(std::vector<Entry>& entries, std::uint32_t begin, std::uint32_t end);
  static double BoxDistance2(const Node& node, const Point& q);
  // The depth-first walk every query shares: the leaves whose box lies
  // within sqrt(bound2) of q, the near child first. leaf(node) may lower
  // bound2 (a variable of the caller's) and returns true to stop the walk;
  // Walk returns whether it was stopped.
  template <typename Leaf>
  bool Walk(const Point& q, const double& bound2, Leaf&& leaf) const;

  std::vector<std::uint32_t> order_;  // the points' indices in tree order
  std::vector<Point> ordered_;        // and the points, for sequential leaf scans
  std::vector<Node> nodes_;
};

}  // namespace ogskel
