#include "inward_normals.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "indexed_heap.h"
#include "sample_geometry.h"
#include "union_find.h"

namespace ogskel {

using geometry::Vec3;

namespace {

// Moments of a sample's 1-ring ({s, neighbours of s}) about the sample.
struct RingMoments {
  double count = 0;
  Vec3 sum{0, 0, 0};                      // sum of (p_j - p_s)
  std::array<double, 6> outer{0, 0, 0, 0, 0, 0};  // sum of (p_j - p_s)(p_j - p_s)^T
};

// Row and column of each entry of an upper-triangle (xx, xy, xz, yy, yz, zz).
constexpr int kUpper[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};

// The covariance of moments taken about some point.
std::array<double, 6> Covariance(const RingMoments& m) {
  const Vec3 mean = geometry::Scale(m.sum, 1.0 / m.count);
  std::array<double, 6> cov;
  for (int k = 0; k < 6; ++k) cov[k] = m.outer[k] / m.count - mean[kUpper[k][0]] * mean[kUpper[k][1]];
  return cov;
}

// See PlaneNormals: the least eigenvalue over the middle one below which a
// 1-ring is flat enough.
constexpr double kFlat = 1e-2;

// Unoriented normals, for the samples marked in `wanted`: the least-variance
// direction of the sample's 1-ring, or of its 2-ring (the 1-rings of the
// sample and its neighbours, about 4 times as many points) where that is the
// flatter fit: under scanner noise a 1-ring (about ten samples) is too small
// to average the noise out, and on a tube only a few spacings wide a 2-ring
// wraps around it and is the rounder fit. Flatness is the least eigenvalue
// over the middle one.
std::vector<Vec3> PlaneNormals(const WorkingPoints& points, const NeighborGraph& g,
                               const std::vector<char>& wanted) {
  const std::size_t n = points.size();
  std::vector<RingMoments> ring(n);
  for (std::uint32_t s = 0; s < n; ++s) {
    if (!wanted[s]) continue;
    RingMoments& m = ring[s];
    m.count = 1;  // the sample itself, at the origin of its moments
    for (std::uint32_t e = g.offset[s]; e < g.offset[s + 1]; ++e) {
      const Vec3 d = geometry::Sub(points.position[g.neighbor[e]], points.position[s]);
      m.count += 1;
      m.sum = geometry::Add(m.sum, d);
      geometry::AddOuter(d, &m.outer);
    }
  }
  std::vector<Vec3> normal(n, Vec3{0, 0, 0});
  for (std::uint32_t s = 0; s < n; ++s) {
    if (!wanted[s] || ring[s].count < 3) continue;
    const geometry::LeastEigen one = geometry::LeastEigenpair(Covariance(ring[s]));
    // A 1-ring this flat already gives the normal to within a few degrees
    // (most samples of a clean scan): the 2-ring is not needed.
    if (one.values[0] < kFlat * one.values[1]) {
      normal[s] = one.vector;
      continue;
    }
    RingMoments two = ring[s];
    for (std::uint32_t e = g.offset[s]; e < g.offset[s + 1]; ++e) {
      const RingMoments& m = ring[g.neighbor[e]];
      if (m.count == 0) continue;
      // Shift the neighbour's moments from its position to this sample's.
      const Vec3 d = geometry::Sub(points.position[g.neighbor[e]], points.position[s]);
      two.count += m.count;
      two.sum = geometry::Add(two.sum, geometry::Add(m.sum, geometry::Scale(d, m.count)));
      for (int k = 0; k < 6; ++k) {
        const int i = kUpper[k][0], j = kUpper[k][1];
        two.outer[k] += m.outer[k] + d[i] * m.sum[j] + m.sum[i] * d[j] + m.count * d[i] * d[j];
      }
    }
    const geometry::LeastEigen both = geometry::LeastEigenpair(Covariance(two));
    const bool wider = both.values[0] * one.values[1] < one.values[0] * both.values[1];
    normal[s] = wider ? both.vector : one.vector;
  }
  return normal;
}

// A step of the orientation walk whose cost (see InwardNormals) is below
// this is trusted to carry the sign: normals within about 40 degrees and the
// edge within about 15 degrees of both tangent planes.
constexpr float kConfidentStep = 0.5f;

bool HasNormal(const Vec3& n) { return geometry::Dot(n, n) > 0; }

}  // namespace

std::vector<Vec3> TangentNormals(const WorkingPoints& points, const NeighborGraph& g) {
  std::vector<char> kept(points.size(), 0);
  for (std::size_t s = 0; s < points.size(); ++s) kept[s] = !g.stray[s];
  return PlaneNormals(points, g, kept);
}

std::vector<Vec3> InwardNormals(const WorkingPoints& points, const NeighborGraph& g, const ReebGraph& r) {
  const std::size_t n = points.size();
  // Where each sample's own Reeb piece says "in": towards the piece's
  // centroid. Samples of no piece (dropped components) get no normal, as the
  // winding number only counts the surface the skeleton is made of.
  std::vector<Vec3> hint(n, Vec3{0, 0, 0});
  std::vector<char> member(n, 0);
  for (std::uint32_t v : r.Nodes()) {
    const Vec3 c = sample_geometry::Centroid(points, r.members(v));
    for (std::uint32_t s : r.members(v)) {
      hint[s] = geometry::Sub(c, points.position[s]);
      member[s] = 1;
    }
  }
  std::vector<Vec3> normal(n, Vec3{0, 0, 0});
  if (g.normal.size() == n) {
    for (std::size_t s = 0; s < n; ++s) {
      if (member[s]) normal[s] = g.normal[s];
    }
  } else {
    normal = PlaneNormals(points, g, member);
  }
  // Prim's algorithm from the lowest-numbered sample of each tree. A step's
  // key is its cost (non-negative floats order as their bits do); ties go to
  // the lower id, so the result depends on the samples only; parent[]
  // remembers the cheapest way in.
  IndexedMinHeap<std::uint32_t> frontier(n);
  std::vector<char> done(n, 0);
  std::vector<float> best(n, std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> parent(n, 0);
  auto reach = [&](std::uint32_t a) {
    for (std::uint32_t e = g.offset[a]; e < g.offset[a + 1]; ++e) {
      const std::uint32_t b = g.neighbor[e];
      if (done[b] || !HasNormal(normal[b])) continue;
      // Coincident samples: only their normals decide.
      const Vec3 d = g.length[e] > 0
                         ? geometry::Scale(geometry::Sub(points.position[b], points.position[a]), 1.0 / g.length[e])
                         : Vec3{0, 0, 0};
      const float cost = static_cast<float>(
          (1 - std::abs(geometry::Dot(normal[a], normal[b]))) +
          std::max(std::abs(geometry::Dot(d, normal[a])), std::abs(geometry::Dot(d, normal[b]))));
      if (!(cost < best[b])) continue;
      best[b] = cost;
      parent[b] = a;
      frontier.Push(b, std::bit_cast<std::uint32_t>(cost));
    }
  };
  for (std::uint32_t root = 0; root < n; ++root) {
    if (done[root] || !HasNormal(normal[root])) continue;
    done[root] = 1;
    parent[root] = root;
    reach(root);
    while (!frontier.empty()) {
      const std::uint32_t to = frontier.Pop().second;
      done[to] = 1;
      if (geometry::Dot(normal[to], normal[parent[to]]) < 0) normal[to] = geometry::Scale(normal[to], -1);
      reach(to);
    }
  }
  // Regions joined by confident steps of the walk take the sign that most of
  // their samples' pieces agree with; an unsure step (normals far from
  // parallel, or an edge far from both tangent planes: noise, a sharp
  // crease, a fold) may have flipped everything after it, so it starts a new
  // region.
  UnionFind region(n);
  for (std::uint32_t s = 0; s < n; ++s) {
    if (done[s] && parent[s] != s && best[s] < kConfidentStep) region.Union(s, parent[s]);
  }
  std::vector<long> agree(n, 0);
  for (std::uint32_t s = 0; s < n; ++s) {
    if (!done[s]) continue;
    const double d = geometry::Dot(normal[s], hint[s]);
    agree[region.Find(s)] += d > 0 ? 1 : d < 0 ? -1 : 0;
  }
  for (std::uint32_t s = 0; s < n; ++s) {
    if (done[s] && agree[region.Find(s)] < 0) normal[s] = geometry::Scale(normal[s], -1);
  }
  return normal;
}

}  // namespace ogskel
