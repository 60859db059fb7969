// ogskel/formats/skeleton_io.h: writing (and reading back) skeleton graphs.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "ogskel/core/skeleton.h"

namespace ogskel::io {

enum class SkeletonFormat {
  kAuto,  // from the extension
  kJson,  // {"format": "ogskel-skeleton", "version": 1, "nodes": [...], "edges": [...], "stats": {...}}
  kPly,   // element vertex (x y z weight radius) + element edge (vertex1 vertex2)
  kObj,   // `v x y z` and `l a b` lines (1-based)
  kSwc,   // neuron SWC: a spanning forest; cycle-closing edges are dropped and listed in comments
};

absl::StatusOr<SkeletonFormat> ParseSkeletonFormat(std::string_view name);
std::string_view SkeletonFormatName(SkeletonFormat format);
// SkeletonFormatFromPath picks the format from the extension (.json .ply .obj .swc).
absl::StatusOr<SkeletonFormat> SkeletonFormatFromPath(std::string_view path);

absl::StatusOr<std::string> SerializeSkeleton(const Skeleton& skeleton, SkeletonFormat format);
absl::Status WriteSkeleton(const std::string& path, const Skeleton& skeleton,
                           SkeletonFormat format = SkeletonFormat::kAuto);

// Reading back (for `ogskel render` and round-trip tests). Stats are restored
// from JSON only; SWC gives the spanning forest written plus the edges listed
// in its cycle comments.
absl::StatusOr<Skeleton> ParseSkeleton(std::string_view bytes, SkeletonFormat format,
                                       std::string_view name);
absl::StatusOr<Skeleton> ReadSkeleton(const std::string& path,
                                      SkeletonFormat format = SkeletonFormat::kAuto);

// Per-point labels (`--labels FILE`): one node index per line, -1 for a point
// that no node absorbed.
absl::Status WritePointLabels(const std::string& path, const Skeleton& skeleton);

}  // namespace ogskel::io
