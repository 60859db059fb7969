// Private: which side of a scanned surface a point lies on, from the samples
// alone: inward normals and the generalized winding number.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <numbers>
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
// -inward. Samples are grouped in cells of 8 median spacings; a group far
// from the query counts as one dipole at its centroid, so a query costs about
// S / 64 + a few near groups instead of S.
class WindingNumber {
 public:
  WindingNumber(const WorkingPoints& points, const NeighborGraph& g, const std::vector<Vec3>& inward)
      : points_(points), inward_(inward), floor_(0.5 * g.median_spacing) {
    const double cell = 8 * g.median_spacing;
    std::map<std::array<std::int64_t, 3>, std::uint32_t> group_of_cell;
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      if (g.stray[s] || geometry::Dot(inward[s], inward[s]) == 0) continue;
      const Vec3& p = points.position[s];
      const std::array<std::int64_t, 3> key{std::int64_t(std::floor(p[0] / cell)),
                                           std::int64_t(std::floor(p[1] / cell)),
                                           std::int64_t(std::floor(p[2] / cell))};
      auto [it, fresh] = group_of_cell.try_emplace(key, static_cast<std::uint32_t>(groups_.size()));
      if (fresh) groups_.emplace_back();
      Group& gr = groups_[it->second];
      const double area = kAreaScale * g.spacing[s] * g.spacing[s];
      gr.members.push_back({s, area});
      gr.area += area;
      gr.centroid = geometry::Add(gr.centroid, geometry::Scale(p, area));
      gr.dipole = geometry::Add(gr.dipole, geometry::Scale(inward[s], -area));
    }
    for (Group& gr : groups_) {
      gr.centroid = geometry::Scale(gr.centroid, 1 / gr.area);
      for (const auto& [s, area] : gr.members) {
        gr.radius = std::max(gr.radius, geometry::Distance(points.position[s], gr.centroid));
      }
    }
  }

  double At(const Vec3& q) const {
    double w = 0;
    for (const Group& gr : groups_) {
      const Vec3 d = geometry::Sub(gr.centroid, q);
      const double dist = geometry::Norm(d);
      if (dist > 3 * gr.radius) {
        w += geometry::Dot(d, gr.dipole) / (4 * std::numbers::pi * dist * dist * dist);
        continue;
      }
      for (const auto& [s, area] : gr.members) {
        const Vec3 e = geometry::Sub(points_.position[s], q);
        const double r = std::max(geometry::Norm(e), floor_);
        w -= area * geometry::Dot(e, inward_[s]) / (4 * std::numbers::pi * r * r * r);
      }
    }
    return w;
  }

 private:
  static constexpr double kAreaScale = std::numbers::pi / 8;
  struct Group {
    std::vector<std::pair<std::uint32_t, double>> members;  // (sample, area)
    double area = 0, radius = 0;
    Vec3 centroid{0, 0, 0}, dipole{0, 0, 0};  // dipole: sum of area * outward normal
  };
  const WorkingPoints& points_;
  const std::vector<Vec3>& inward_;
  double floor_;
  std::vector<Group> groups_;
};

}  // namespace ogskel
