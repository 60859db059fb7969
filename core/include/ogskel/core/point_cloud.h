// ogskel/core/point_cloud.h: the core's view of its input.
#pragma once

#include <cstddef>

#include "absl/status/status.h"

namespace ogskel {

// PointCloudView is a non-owning view of `size` points stored as interleaved
// float32 x, y, z (3 * size floats, no padding). The caller keeps the storage
// alive for as long as the view is used; the core never copies or modifies it
// beyond what an algorithm needs internally.
struct PointCloudView {
  const float* xyz = nullptr;
  std::size_t size = 0;

  const float* point(std::size_t i) const { return xyz + 3 * i; }
  bool empty() const { return size == 0; }
};

// ValidatePointCloud returns InvalidArgument when the view is empty, has a null
// pointer, or holds a NaN or infinite coordinate (naming the first bad point
// index and axis); OK otherwise. Cost: O(N), one pass.
absl::Status ValidatePointCloud(PointCloudView cloud);

}  // namespace ogskel
