#include "kd_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "k_best.h"

namespace ogskel {
namespace {

constexpr std::uint32_t kLeafSize = 12;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

double Distance2(const KdTree::Point& a, const KdTree::Point& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

KdTree::KdTree(const std::vector<Point>& points) {
  // The build partitions copies of the points with their indices, not
  // indices into the points: each comparison then reads the element it
  // moves instead of a point anywhere in memory (the 1M dragon's tree of
  // 38,732 samples: 6.0 -> 5.0 ms). The tree is the same either way.
  std::vector<Entry> entries(points.size());
  for (std::uint32_t i = 0; i < entries.size(); ++i) entries[i] = {points[i], i};
  nodes_.reserve(2 * (points.size() / kLeafSize + 1));
  if (!points.empty()) Build(entries, 0, static_cast<std::uint32_t>(points.size()));
  order_.resize(points.size());
  ordered_.resize(points.size());
  for (std::size_t t = 0; t < points.size(); ++t) {
    order_[t] = entries[t].index;
    ordered_[t] = entries[t].p;
  }
}

std::uint32_t KdTree::Build(std::vector<Entry>& entries, std::uint32_t begin, std::uint32_t end) {
  const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back({});
  Node node;
  node.begin = begin;
  node.end = end;
  node.lo = node.hi = entries[begin].p;
  for (std::uint32_t k = begin + 1; k < end; ++k) {
    const Point& p = entries[k].p;
    for (int a = 0; a < 3; ++a) {
      node.lo[a] = std::min(node.lo[a], p[a]);
      node.hi[a] = std::max(node.hi[a], p[a]);
    }
  }
  if (end - begin > kLeafSize) {
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (node.hi[a] - node.lo[a] > node.hi[axis] - node.lo[axis]) axis = a;
    }
    if (node.hi[axis] > node.lo[axis]) {
      const std::uint32_t mid = begin + (end - begin) / 2;
      // Ties by index keep the build independent of the standard library.
      std::nth_element(entries.begin() + begin, entries.begin() + mid, entries.begin() + end,
                       [&](const Entry& x, const Entry& y) {
                         const double px = x.p[axis], py = y.p[axis];
                         return px < py || (px == py && x.index < y.index);
                       });
      node.axis = axis;
      node.split = entries[mid].p[axis];
      node.left = Build(entries, begin, mid);
      node.right = Build(entries, mid, end);
    }
  }
  nodes_[id] = node;
  return id;
}

double KdTree::BoxDistance2(const Node& node, const Point& q) {
  double d = 0;
  for (int a = 0; a < 3; ++a) {
    const double t = q[a] < node.lo[a] ? node.lo[a] - q[a] : q[a] > node.hi[a] ? q[a] - node.hi[a] : 0;
    d += t * t;
  }
  return d;
}

template <typename Leaf>
bool KdTree::Walk(const Point& q, const double& bound2, Leaf&& leaf) const {
  if (nodes_.empty()) return false;
  std::uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (BoxDistance2(node, q) > bound2) continue;
    if (node.left == 0) {
      if (leaf(node)) return true;
      continue;
    }
    // Visit the near child first (pushed last).
    const bool left_first = q[node.axis] < node.split;
    stack[top++] = left_first ? node.right : node.left;
    stack[top++] = left_first ? node.left : node.right;
  }
  return false;
}

void KdTree::Nearest(const Point& q, std::size_t k, std::vector<Neighbor>* out) const {
  // The best k so far, sorted (k is small: insertion beats a heap).
  KBest best(k, out);
  if (k == 0) return;
  Walk(q, best.worst(), [&](const Node& node) {
    for (std::uint32_t t = node.begin; t < node.end; ++t) best.Offer(Distance2(ordered_[t], q), order_[t]);
    return false;
  });
}

KdTree::Neighbor KdTree::NearestOne(const Point& q, std::uint32_t exclude) const {
  Neighbor best{std::numeric_limits<double>::infinity(), kNone};
  Walk(q, best.first, [&](const Node& node) {
    for (std::uint32_t t = node.begin; t < node.end; ++t) {
      const std::uint32_t i = order_[t];
      if (i == exclude) continue;
      const Neighbor cand{Distance2(ordered_[t], q), i};
      if (cand < best) best = cand;
    }
    return false;
  });
  return best;
}

bool KdTree::AnyWithin(const Point& q, double r) const {
  if (!(r >= 0)) return false;
  // r^2 rounded may fall below a squared distance whose root is still <= r:
  // boxes and points are screened against a slightly larger bound, and a
  // point counts when its distance, as callers take it (the root), is <= r.
  const double r2 = r * r * (1 + 8 * std::numeric_limits<double>::epsilon());
  return Walk(q, r2, [&](const Node& node) {
    for (std::uint32_t t = node.begin; t < node.end; ++t) {
      const double d2 = Distance2(ordered_[t], q);
      if (d2 <= r2 && std::sqrt(d2) <= r) return true;
    }
    return false;
  });
}

}  // namespace ogskel
