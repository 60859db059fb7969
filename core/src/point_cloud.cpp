#include "ogskel/core/point_cloud.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace ogskel {

absl::Status ValidatePointCloud(PointCloudView cloud) {
  if (cloud.size == 0) return absl::InvalidArgumentError("the point cloud is empty");
  if (cloud.xyz == nullptr) {
    return absl::InvalidArgumentError("the point cloud has no coordinate storage (null pointer)");
  }
  const std::size_t n = 3 * cloud.size;
  for (std::size_t i = 0; i < n; ++i) {
    // One branch per coordinate; std::isfinite covers NaN and both infinities.
    if (!std::isfinite(cloud.xyz[i])) {
      static constexpr char kAxis[] = {'x', 'y', 'z'};
      return absl::InvalidArgumentError(absl::StrCat(
          "point ", i / 3, " has a non-finite ", std::string(1, kAxis[i % 3]),
          " coordinate (", std::isnan(cloud.xyz[i]) ? "NaN" : "Inf", ")"));
    }
  }
  return absl::OkStatus();
}

}  // namespace ogskel
