#include "ogskel/formats/labelled_cloud.h"

#include "common.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/formats/file_io.h"
#include "ogskel/formats/local_frame.h"

namespace ogskel::io {

absl::StatusOr<std::string> SerializeLabelledCloud(const PointCloud& cloud,
                                                   const std::vector<std::uint32_t>& labels) {
  const std::size_t n = cloud.size();
  if (labels.size() != n) {
    return absl::InvalidArgumentError(internal::Cat("labelled cloud: ", labels.size(),
                                                    " labels for ", n, " points"));
  }
  std::string out = internal::Cat(
      "ply\nformat binary_little_endian 1.0\ncomment ogskel: points and the skeleton node each "
      "went to (-1: none)\nelement vertex ",
      n, "\nproperty double x\nproperty double y\nproperty double z\nproperty int node\nend_header\n");
  out.reserve(out.size() + n * 28);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      internal::AppendLE<double>(&out, FromLocal(cloud.xyz[3 * i + a], cloud.origin[a]));
    }
    const std::int32_t node = labels[i] == Skeleton::kNoNode ? -1 : static_cast<std::int32_t>(labels[i]);
    internal::AppendLE<std::int32_t>(&out, node);
  }
  return out;
}

absl::Status WriteLabelledCloud(const std::string& path, const PointCloud& cloud,
                                const std::vector<std::uint32_t>& labels) {
  absl::StatusOr<std::string> bytes = SerializeLabelledCloud(cloud, labels);
  if (!bytes.ok()) return absl::InvalidArgumentError(internal::Cat(path, ": ", bytes.status().message()));
  return WriteFileAtomically(path, *bytes);
}

}  // namespace ogskel::io
