// Helpers shared by the formats tests.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "gtest/gtest.h"
#include "ogskel/formats/point_cloud_io.h"

namespace ogskel::io::testing {

// Debian's Abseil has its own string_view: compare messages as std::string.
inline std::string Msg(const absl::Status& s) { return std::string(s.message()); }

// n random points in [-scale, scale]^3, fixed seed.
inline PointCloud RandomCloud(std::size_t n, std::uint32_t seed = 1, float scale = 10.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  PointCloud c;
  c.xyz.resize(3 * n);
  for (float& v : c.xyz) v = u(rng);
  return c;
}

template <typename T>
void Put(std::string* out, T v, bool big = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  out->append(b, sizeof(T));
}

// A unique scratch path under the test's temp dir.
inline std::string TempPath(const std::string& file) {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "ogskel_formats_tests";
  std::filesystem::create_directories(dir);
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string prefix = info ? std::string(info->test_suite_name()) + "_" + info->name() + "_" : "";
  return (dir / (prefix + file)).string();
}

#define EXPECT_ERROR(expr, code_, substr)                                         \
  do {                                                                            \
    auto _st = (expr).status();                                                   \
    EXPECT_EQ(_st.code(), code_) << _st;                                          \
    EXPECT_THAT(::ogskel::io::testing::Msg(_st), ::testing::HasSubstr(substr));   \
  } while (0)

}  // namespace ogskel::io::testing
