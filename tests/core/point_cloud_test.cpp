#include "ogskel/core/point_cloud.h"

#include <cmath>
#include <limits>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ogskel {
namespace {

using ::testing::HasSubstr;

TEST(ValidatePointCloud, RejectsEmpty) {
  absl::Status s = ValidatePointCloud({nullptr, 0});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("empty"));
}

TEST(ValidatePointCloud, NamesFirstNonFiniteIndex) {
  std::vector<float> xyz = {0, 0, 0, 1, 1, 1, 2, std::numeric_limits<float>::quiet_NaN(), 2,
                            3, 3, std::numeric_limits<float>::infinity()};
  absl::Status s = ValidatePointCloud({xyz.data(), 4});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("point 2"));
  EXPECT_THAT(s.message(), HasSubstr("y"));
  EXPECT_THAT(s.message(), HasSubstr("NaN"));
}

TEST(ValidatePointCloud, AcceptsFinite) {
  std::vector<float> xyz = {0, 0, 0, 1e30f, -1e30f, 5};
  EXPECT_TRUE(ValidatePointCloud({xyz.data(), 2}).ok());
}

}  // namespace
}  // namespace ogskel
