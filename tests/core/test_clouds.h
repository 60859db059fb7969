// tests/core/test_clouds.h: small deterministic point clouds for the core tests.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "ogskel/core/point_cloud.h"

namespace ogskel::testing_util {

using Cloud = std::vector<float>;  // interleaved x, y, z

inline PointCloudView View(const Cloud& c) { return {c.data(), c.size() / 3}; }

inline Cloud UniformCloud(std::size_t n, std::uint64_t seed, double lo = -1, double hi = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  Cloud c(3 * n);
  for (float& v : c) v = static_cast<float>(u(rng));
  return c;
}

// Gaussian blobs of very different sizes plus a sparse uniform background:
// leaves of many depths side by side.
inline Cloud ClusteredCloud(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> g(0, 1);
  const std::array<std::array<double, 4>, 3> blobs = {{{0.3, 0.2, -0.1, 0.002},
                                                       {-0.5, -0.4, 0.6, 0.05},
                                                       {0.6, -0.6, -0.5, 0.2}}};
  Cloud c;
  c.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t kind = i % 5;
    for (int a = 0; a < 3; ++a) {
      double v;
      if (kind < 3) {
        v = blobs[kind][a] + blobs[kind][3] * g(rng);
      } else {
        v = u(rng);
      }
      c.push_back(static_cast<float>(v));
    }
  }
  return c;
}

// `distinct` random points, each repeated 1..max_copies times.
inline Cloud DuplicatesCloud(std::size_t distinct, int max_copies, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-3, 5);
  std::uniform_int_distribution<int> copies(1, max_copies);
  Cloud c;
  for (std::size_t i = 0; i < distinct; ++i) {
    const float p[3] = {float(u(rng)), float(u(rng)), float(u(rng))};
    const int k = copies(rng);
    for (int j = 0; j < k; ++j) c.insert(c.end(), p, p + 3);
  }
  return c;
}

// The points of `c` in a random order (fixed seed); perm[i] = source index of point i.
inline Cloud Shuffled(const Cloud& c, std::uint64_t seed, std::vector<std::uint32_t>* perm = nullptr) {
  const std::size_t n = c.size() / 3;
  std::vector<std::uint32_t> p(n);
  for (std::uint32_t i = 0; i < n; ++i) p[i] = i;
  std::mt19937_64 rng(seed);
  std::shuffle(p.begin(), p.end(), rng);
  Cloud out(c.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) out[3 * i + a] = c[3 * p[i] + a];
  }
  if (perm) *perm = p;
  return out;
}

}  // namespace ogskel::testing_util
