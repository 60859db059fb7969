// tests/support/scan.h: the seeded synthetic scans the end-to-end tests send
// (1 % noise, no outliers), and a view of them.
#pragma once

#include <cstdint>
#include <vector>

#include "ogskel/core/point_cloud.h"
#include "ogskel/synthetic/shapes.h"

namespace ogskel::testing_support {

inline std::vector<float> Scan(synthetic::Shape shape, std::uint64_t points,
                               std::uint64_t seed = 1) {
  synthetic::ScanOptions o;
  o.points = points;
  o.seed = seed;
  o.noise = 0.01;
  return synthetic::GenerateScan(shape, o).xyz;
}

inline PointCloudView View(const std::vector<float>& xyz) { return {xyz.data(), xyz.size() / 3}; }

}  // namespace ogskel::testing_support
