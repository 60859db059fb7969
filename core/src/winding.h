// Private: which side of a scanned surface a point lies on, from the samples
// alone: inward normals and the generalized winding number.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <numbers>
#include <tuple>
#include <utility>
#include <vector>

#include "geometry.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/reeb_graph.h"
#include "ogskel/core/working_points.h"
#include "inward_normals.h"

namespace ogskel {

using geometry::Vec3;

// The median of winding numbers w (not empty), clamped to 0.25 .. 1: about 1
// inside a closed scan, 0.5 inside a one-sided one, so that "inside" can be
// judged relative to how closed the scan is.
inline double ClampedMedian(std::vector<double> w) {
  std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
  return std::clamp(w[w.size() / 2], 0.25, 1.0);
}

// Generalized winding number of the sampled surface (Jacobson et al. 2013;
// Barill et al. 2018 for the far-field sum): each sample is a disc of area
// pi s^2 / k (k = 8, the spacing's neighbour count) with outward normal
// -inward. Samples are clustered in cubes of 2, 8 and 32 median spacings (each
// level's cubes made of 4 x 4 x 4 of the level below); a cluster farther from
// the query than kFar times its radius counts as one dipole at its centroid.
// A query then sums a few dozen large clusters, the smaller ones near it and
// the samples within a few spacings, instead of every sample (with one level
// of 8 spacings, the exact sum near the query was most of a query's cost).
class WindingNumber {
 public:
  WindingNumber(const WorkingPoints& points, const NeighborGraph& g, const std::vector<Vec3>& inward)
      : points_(points), inward_(inward), floor_(0.5 * g.median_spacing) {
    const double cell = kFinestCell * g.median_spacing;
    // Samples ordered by their cube at every level (coarsest first), so that
    // each cluster is a run of the level below.
    using Cube = std::array<std::int64_t, 3>;
    struct Keyed {
      std::array<Cube, kLevels> cube;  // the sample's cube at each level, finest first
      std::uint32_t sample;
    };
    std::vector<Keyed> keyed;
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      if (g.stray[s] || geometry::Dot(inward[s], inward[s]) == 0) continue;
      const Vec3& p = points.position[s];
      Keyed k;
      k.sample = s;
      k.cube[0] = {std::int64_t(std::floor(p[0] / cell)), std::int64_t(std::floor(p[1] / cell)),
                   std::int64_t(std::floor(p[2] / cell))};
      for (int level = 1; level < kLevels; ++level) {
        for (int a = 0; a < 3; ++a) k.cube[level][a] = FloorDiv(k.cube[level - 1][a], kSide);
      }
      keyed.push_back(k);
    }
    // Sorted by coarsest cube, then cube by cube down the levels, then by
    // sample. A finer cube is kSide^3 of the coarser one, so below the
    // coarsest the order is that of the offsets within the parent cube,
    // which pack into a few bits: the sort compares a small key instead of
    // every level's cube.
    static_assert(kSide == 4, "offsets within a parent cube take 2 bits an axis");
    struct Order {
      Cube coarsest;
      std::uint32_t offsets;  // (level kLevels-2 .. 0) x (x, y, z), 2 bits each, most significant first
      std::uint32_t index;    // into keyed (ascending sample)
      bool operator<(const Order& o) const {
        return std::tie(coarsest, offsets, index) < std::tie(o.coarsest, o.offsets, o.index);
      }
    };
    std::vector<Order> order(keyed.size());
    for (std::uint32_t t = 0; t < keyed.size(); ++t) {
      Order& o = order[t];
      o.coarsest = keyed[t].cube[kLevels - 1];
      o.offsets = 0;
      for (int level = kLevels - 2; level >= 0; --level) {
        for (int a = 0; a < 3; ++a) {
          o.offsets = (o.offsets << 2) | std::uint32_t(keyed[t].cube[level][a] - kSide * keyed[t].cube[level + 1][a]);
        }
      }
      o.index = t;
    }
    std::sort(order.begin(), order.end());
    {
      std::vector<Keyed> sorted(keyed.size());
      for (std::size_t t = 0; t < order.size(); ++t) sorted[t] = keyed[order[t].index];
      keyed = std::move(sorted);
    }
    for (const Keyed& k : keyed) {
      const double area = kAreaScale * g.spacing[k.sample] * g.spacing[k.sample];
      samples_.push_back({k.sample, area});
    }
    // Level 0 over the samples, each next level over the one below.
    for (int level = 0; level < kLevels; ++level) {
      std::vector<Cluster>& out = levels_[level];
      const std::size_t below = level == 0 ? samples_.size() : levels_[level - 1].size();
      std::size_t begin = 0;
      while (begin < below) {
        // A run of children in the same cube at this level (a child's cube
        // is its first sample's).
        auto cube_of = [&](std::size_t child) {
          std::size_t t = child;
          for (int l = level - 1; l >= 0; --l) t = levels_[l][t].begin;
          return keyed[t].cube[level];
        };
        const auto cube = cube_of(begin);
        std::size_t end = begin + 1;
        while (end < below && cube_of(end) == cube) ++end;
        Cluster c;
        c.begin = static_cast<std::uint32_t>(begin);
        c.end = static_cast<std::uint32_t>(end);
        for (std::size_t t = begin; t < end; ++t) {
          if (level == 0) {
            const auto [smp, area] = samples_[t];
            c.area += area;
            c.centroid = geometry::Add(c.centroid, geometry::Scale(points.position[smp], area));
            c.dipole = geometry::Add(c.dipole, geometry::Scale(inward[smp], -area));
          } else {
            const Cluster& child = levels_[level - 1][t];
            c.area += child.area;
            c.centroid = geometry::Add(c.centroid, geometry::Scale(child.centroid, child.area));
            c.dipole = geometry::Add(c.dipole, child.dipole);
          }
        }
        c.centroid = geometry::Scale(c.centroid, 1 / c.area);
        // Every sample lies within the radius: exactly for level 0, a bound
        // through the children's balls above it.
        for (std::size_t t = begin; t < end; ++t) {
          c.radius = std::max(c.radius, level == 0 ? geometry::Distance(points.position[samples_[t].first], c.centroid)
                                                   : geometry::Distance(levels_[level - 1][t].centroid, c.centroid) +
                                                         levels_[level - 1][t].radius);
        }
        out.push_back(c);
        begin = end;
      }
    }
  }

  double At(const Vec3& q) const {
    double w = 0;
    const std::vector<Cluster>& top = levels_[kLevels - 1];
    for (std::uint32_t t = 0; t < top.size(); ++t) Add(kLevels - 1, t, q, &w);
    return w;
  }

 private:
  static constexpr double kAreaScale = std::numbers::pi / 8;
  // The finest cubes' side, in median spacings; each level's cubes are kSide
  // of the level below's a side.
  static constexpr double kFinestCell = 2;
  static constexpr std::int64_t kSide = 4;
  static constexpr int kLevels = 3;
  // A cluster this many times its radius from the query counts as one dipole.
  static constexpr double kFar = 3;

  struct Cluster {
    std::uint32_t begin = 0, end = 0;  // children: clusters of the level below, or samples_
    double area = 0, radius = 0;
    Vec3 centroid{0, 0, 0}, dipole{0, 0, 0};  // dipole: sum of area * outward normal
  };

  void Add(int level, std::uint32_t id, const Vec3& q, double* w) const {
    const Cluster& c = levels_[level][id];
    const Vec3 d = geometry::Sub(c.centroid, q);
    const double dist = geometry::Norm(d);
    if (dist > kFar * c.radius) {
      *w += geometry::Dot(d, c.dipole) / (4 * std::numbers::pi * dist * dist * dist);
      return;
    }
    if (level > 0) {
      for (std::uint32_t t = c.begin; t < c.end; ++t) Add(level - 1, t, q, w);
      return;
    }
    for (std::uint32_t t = c.begin; t < c.end; ++t) {
      const auto [s, area] = samples_[t];
      const Vec3 e = geometry::Sub(points_.position[s], q);
      const double r = std::max(geometry::Norm(e), floor_);
      *w -= area * geometry::Dot(e, inward_[s]) / (4 * std::numbers::pi * r * r * r);
    }
  }

  static std::int64_t FloorDiv(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

  const WorkingPoints& points_;
  const std::vector<Vec3>& inward_;
  double floor_;
  std::vector<std::pair<std::uint32_t, double>> samples_;  // (sample, area), cube by cube
  std::array<std::vector<Cluster>, kLevels> levels_;
};

}  // namespace ogskel
