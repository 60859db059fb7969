// Internal: one parser and one serializer per point-cloud format.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "ogskel/formats/point_cloud_io.h"

namespace ogskel::io::internal {

// `max_points` (0 = no limit): a file holding more points is OutOfRange
// (CheckPointLimit), found from the header where there is one, before the
// points are read.
absl::StatusOr<PointCloud> ParsePly(std::string_view bytes, std::string_view name, CloudFileInfo* info,
                                    std::uint64_t max_points);
absl::StatusOr<PointCloud> ParseXyz(std::string_view bytes, std::string_view name, CloudFileInfo* info,
                                    std::uint64_t max_points);
absl::StatusOr<PointCloud> ParsePcd(std::string_view bytes, std::string_view name, CloudFileInfo* info,
                                    std::uint64_t max_points);
absl::StatusOr<PointCloud> ParseLas(std::string_view bytes, std::string_view name, CloudFileInfo* info,
                                    std::uint64_t max_points);
// Mesh files, their vertices (mesh.cpp).
absl::StatusOr<PointCloud> ParseObj(std::string_view bytes, std::string_view name, CloudFileInfo* info,
                                    std::uint64_t max_points);
absl::StatusOr<PointCloud> ParseStl(std::string_view bytes, std::string_view name, CloudFileInfo* info,
                                    std::uint64_t max_points);
absl::StatusOr<PointCloud> ParseOff(std::string_view bytes, std::string_view name, CloudFileInfo* info,
                                    std::uint64_t max_points);

// OutOfRange "NAME: the file holds N points, more than the limit of M"
// when max_points > 0 and points > max_points.
absl::Status CheckPointLimit(std::string_view name, std::uint64_t points, std::uint64_t max_points);

absl::StatusOr<std::string> SerializePly(PointCloudView cloud, CloudEncoding encoding);
absl::StatusOr<std::string> SerializeXyz(PointCloudView cloud, CloudEncoding encoding);
absl::StatusOr<std::string> SerializePcd(PointCloudView cloud, CloudEncoding encoding);
absl::StatusOr<std::string> SerializeLas(PointCloudView cloud, CloudEncoding encoding);

// Content sniffing: the PCD header's first keyword line; an OFF keyword
// line; binary STL's exact size or ascii STL's "solid ... facet".
bool LooksLikePcd(std::string_view bytes);
bool LooksLikeOff(std::string_view bytes);
bool LooksLikeStl(std::string_view bytes);

}  // namespace ogskel::io::internal
