// Internal: one parser and one serializer per point-cloud format.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "ogskel/formats/point_cloud_io.h"

namespace ogskel::io::internal {

absl::StatusOr<PointCloud> ParsePly(std::string_view bytes, std::string_view name, CloudFileInfo* info);
absl::StatusOr<PointCloud> ParseXyz(std::string_view bytes, std::string_view name, CloudFileInfo* info);
absl::StatusOr<PointCloud> ParsePcd(std::string_view bytes, std::string_view name, CloudFileInfo* info);
absl::StatusOr<PointCloud> ParseLas(std::string_view bytes, std::string_view name, CloudFileInfo* info);

absl::StatusOr<std::string> SerializePly(PointCloudView cloud, CloudEncoding encoding);
absl::StatusOr<std::string> SerializeXyz(PointCloudView cloud, CloudEncoding encoding);
absl::StatusOr<std::string> SerializePcd(PointCloudView cloud, CloudEncoding encoding);
absl::StatusOr<std::string> SerializeLas(PointCloudView cloud, CloudEncoding encoding);

// Content sniffing: the PCD header's first keyword line.
bool LooksLikePcd(std::string_view bytes);

}  // namespace ogskel::io::internal
