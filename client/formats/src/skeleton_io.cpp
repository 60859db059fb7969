// Skeleton format selection, files, dispatch, and point labels.
#include "ogskel/formats/skeleton_io.h"

#include <algorithm>

#include "common.h"
#include "ply.h"
#include "skeleton_internal.h"

namespace ogskel::io {
namespace internal {

absl::Status NormalizeEdges(Skeleton* skeleton, std::string_view name) {
  const std::size_t n = skeleton->nodes.size();
  for (std::size_t i = 0; i < skeleton->edges.size(); ++i) {
    auto& e = skeleton->edges[i];
    if (e[0] >= n || e[1] >= n) {
      return Invalid(name, "edge ", i, " (", e[0], ", ", e[1], ") names a node beyond the ", n,
                     " nodes");
    }
    if (e[0] == e[1]) return Invalid(name, "edge ", i, " joins node ", e[0], " to itself");
    if (e[0] > e[1]) std::swap(e[0], e[1]);
  }
  std::sort(skeleton->edges.begin(), skeleton->edges.end());
  skeleton->edges.erase(std::unique(skeleton->edges.begin(), skeleton->edges.end()),
                        skeleton->edges.end());
  return absl::OkStatus();
}

}  // namespace internal

absl::StatusOr<SkeletonFormat> ParseSkeletonFormat(std::string_view name) {
  if (name == "auto") return SkeletonFormat::kAuto;
  if (name == "json") return SkeletonFormat::kJson;
  if (name == "ply") return SkeletonFormat::kPly;
  if (name == "obj") return SkeletonFormat::kObj;
  if (name == "swc") return SkeletonFormat::kSwc;
  return absl::InvalidArgumentError(internal::Cat("unknown skeleton format ", internal::Quote(name),
                                                 " (expected auto, json, ply, obj or swc)"));
}

std::string_view SkeletonFormatName(SkeletonFormat format) {
  switch (format) {
    case SkeletonFormat::kAuto: return "auto";
    case SkeletonFormat::kJson: return "json";
    case SkeletonFormat::kPly: return "ply";
    case SkeletonFormat::kObj: return "obj";
    case SkeletonFormat::kSwc: return "swc";
  }
  return "auto";
}

absl::StatusOr<SkeletonFormat> SkeletonFormatFromPath(std::string_view path) {
  std::string ext = internal::Extension(path);
  if (ext == "json") return SkeletonFormat::kJson;
  if (ext == "ply") return SkeletonFormat::kPly;
  if (ext == "obj") return SkeletonFormat::kObj;
  if (ext == "swc") return SkeletonFormat::kSwc;
  return absl::InvalidArgumentError(internal::Cat(
      path, ": cannot tell the skeleton format from the extension (use .json .ply .obj or .swc)"));
}

absl::StatusOr<std::string> SerializeSkeleton(const Skeleton& skeleton, SkeletonFormat format) {
  Skeleton copy;
  const Skeleton* sk = &skeleton;
  // Writers assume edges once each, a < b, in range; normalise a copy if needed.
  bool normal = true;
  for (std::size_t i = 0; i < skeleton.edges.size() && normal; ++i) {
    const auto& e = skeleton.edges[i];
    normal = e[0] < e[1] && e[1] < skeleton.nodes.size() && (i == 0 || skeleton.edges[i - 1] < e);
  }
  if (!normal) {
    copy = skeleton;
    absl::Status s = internal::NormalizeEdges(&copy, "skeleton");
    if (!s.ok()) return s;
    sk = &copy;
  }
  switch (format) {
    case SkeletonFormat::kJson: return internal::SerializeSkeletonJson(*sk);
    case SkeletonFormat::kPly: return internal::SerializeSkeletonPly(*sk);
    case SkeletonFormat::kObj: return internal::SerializeSkeletonObj(*sk);
    case SkeletonFormat::kSwc: return internal::SerializeSkeletonSwc(*sk);
    case SkeletonFormat::kAuto: break;
  }
  return absl::InvalidArgumentError("SerializeSkeleton needs a concrete format, not auto");
}

absl::Status WriteSkeleton(const std::string& path, const Skeleton& skeleton, SkeletonFormat format) {
  if (format == SkeletonFormat::kAuto) {
    absl::StatusOr<SkeletonFormat> f = SkeletonFormatFromPath(path);
    if (!f.ok()) return f.status();
    format = *f;
  }
  absl::StatusOr<std::string> bytes = SerializeSkeleton(skeleton, format);
  if (!bytes.ok()) {
    return absl::Status(bytes.status().code(), internal::Cat(path, ": ", bytes.status().message()));
  }
  return internal::WriteFileBytes(path, *bytes);
}

absl::StatusOr<Skeleton> ParseSkeleton(std::string_view bytes, SkeletonFormat format,
                                       std::string_view name) {
  if (format == SkeletonFormat::kAuto) {
    std::string_view head = internal::StripSpace(bytes.substr(0, 64));
    if (internal::HasPlyMagic(bytes)) {
      format = SkeletonFormat::kPly;
    } else if (!head.empty() && head.front() == '{') {
      format = SkeletonFormat::kJson;
    } else {
      absl::StatusOr<SkeletonFormat> f = SkeletonFormatFromPath(name);
      if (!f.ok()) return f.status();
      format = *f;
    }
  }
  switch (format) {
    case SkeletonFormat::kJson: return internal::ParseSkeletonJson(bytes, name);
    case SkeletonFormat::kPly: return internal::ParseSkeletonPly(bytes, name);
    case SkeletonFormat::kObj: return internal::ParseSkeletonObj(bytes, name);
    case SkeletonFormat::kSwc: return internal::ParseSkeletonSwc(bytes, name);
    case SkeletonFormat::kAuto: break;
  }
  return internal::Invalid(name, "unknown skeleton format");
}

absl::StatusOr<Skeleton> ReadSkeleton(const std::string& path, SkeletonFormat format) {
  absl::StatusOr<std::string> bytes = internal::ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  return ParseSkeleton(*bytes, format, path);
}

absl::Status WritePointLabels(const std::string& path, const Skeleton& skeleton) {
  std::string out;
  out.reserve(skeleton.point_labels.size() * 6);
  for (std::uint32_t label : skeleton.point_labels) {
    if (label == Skeleton::kNoNode) {
      out += "-1\n";
    } else {
      internal::AppendInt(&out, label);
      out += '\n';
    }
  }
  return internal::WriteFileBytes(path, out);
}

}  // namespace ogskel::io
