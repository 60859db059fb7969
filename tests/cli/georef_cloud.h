// tests/cli/georef_cloud.h: one synthetic scan written twice as text, at the
// origin and shifted by a UTM-like offset, with every coordinate exact in
// both files (for the georeferenced CLI tests, local and remote).
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "ogskel/synthetic/shapes.h"

namespace ogskel::cli {

inline constexpr std::array<double, 3> kUtmShift = {500000, 5400000, 300};

// GeorefXyz: a tree scan centred on 0 and put on a 2^-20 grid (as a LAS
// scale would), so that each coordinate + the shift is exact in double; as
// "x y z" lines of that sum with 17 digits.
inline std::string GeorefXyz(const std::array<double, 3>& shift, std::uint64_t points = 20000) {
  synthetic::ScanOptions o;
  o.points = points;
  o.noise = 0.01;
  o.seed = 5;
  const synthetic::Scan scan = synthetic::GenerateScan(synthetic::Shape::kTree, o);
  const std::size_t n = scan.xyz.size() / 3;
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min<double>(lo[a], scan.xyz[3 * i + a]);
      hi[a] = std::max<double>(hi[a], scan.xyz[3 * i + a]);
    }
  }
  std::string out;
  char buf[160];
  for (std::size_t i = 0; i < n; ++i) {
    double p[3];
    for (int a = 0; a < 3; ++a) {
      const double centred = scan.xyz[3 * i + a] - std::round((lo[a] + hi[a]) / 2);
      p[a] = std::round(centred * 1048576.0) / 1048576.0 + shift[a];
    }
    std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    out += buf;
  }
  return out;
}

}  // namespace ogskel::cli
