// Internal: one parser and one serializer per skeleton format.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "ogskel/core/skeleton.h"

namespace ogskel::io::internal {

std::string SerializeSkeletonJson(const Skeleton& skeleton);
std::string SerializeSkeletonPly(const Skeleton& skeleton);
std::string SerializeSkeletonObj(const Skeleton& skeleton);
std::string SerializeSkeletonSwc(const Skeleton& skeleton);

absl::StatusOr<Skeleton> ParseSkeletonJson(std::string_view bytes, std::string_view name);
absl::StatusOr<Skeleton> ParseSkeletonPly(std::string_view bytes, std::string_view name);
absl::StatusOr<Skeleton> ParseSkeletonObj(std::string_view bytes, std::string_view name);
absl::StatusOr<Skeleton> ParseSkeletonSwc(std::string_view bytes, std::string_view name);

// Checks that every edge joins two different existing nodes, then stores each
// edge once as (a < b), sorted. InvalidArgument naming `name` otherwise.
absl::Status NormalizeEdges(Skeleton* skeleton, std::string_view name);

}  // namespace ogskel::io::internal
