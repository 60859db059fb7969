// Point-cloud format selection, files and dispatch to the per-format code.
#include "ogskel/formats/point_cloud_io.h"

#include "common.h"
#include "formats_internal.h"
#include "ply.h"

namespace ogskel::io {
namespace {

using internal::Extension;

// Format from the extension; kAuto when unknown.
CloudFormat FormatFromExtension(std::string_view path) {
  std::string ext = Extension(path);
  if (ext == "ply") return CloudFormat::kPly;
  if (ext == "xyz" || ext == "txt" || ext == "csv" || ext == "pts" || ext == "asc") return CloudFormat::kXyz;
  if (ext == "pcd") return CloudFormat::kPcd;
  if (ext == "las" || ext == "laz") return CloudFormat::kLas;
  if (ext == "obj") return CloudFormat::kObj;
  if (ext == "stl") return CloudFormat::kStl;
  if (ext == "off") return CloudFormat::kOff;
  return CloudFormat::kAuto;
}

CloudFormat FormatFromContent(std::string_view bytes) {
  if (internal::HasPlyMagic(bytes)) return CloudFormat::kPly;
  if (bytes.substr(0, 4) == "LASF") return CloudFormat::kLas;
  if (internal::LooksLikePcd(bytes)) return CloudFormat::kPcd;
  if (internal::LooksLikeOff(bytes)) return CloudFormat::kOff;
  if (internal::LooksLikeStl(bytes)) return CloudFormat::kStl;
  return CloudFormat::kAuto;
}

bool LooksLikeText(std::string_view bytes) {
  std::string_view head = bytes.substr(0, 512);
  for (char c : head) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 32 && !internal::IsSpace(c)) return false;
    if (u >= 127) return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<CloudFormat> ParseCloudFormat(std::string_view name) {
  if (name == "auto") return CloudFormat::kAuto;
  if (name == "ply") return CloudFormat::kPly;
  if (name == "xyz" || name == "txt" || name == "csv") return CloudFormat::kXyz;
  if (name == "pcd") return CloudFormat::kPcd;
  if (name == "las") return CloudFormat::kLas;
  if (name == "obj") return CloudFormat::kObj;
  if (name == "stl") return CloudFormat::kStl;
  if (name == "off") return CloudFormat::kOff;
  return absl::InvalidArgumentError(internal::Cat(
      "unknown point cloud format ", internal::Quote(name),
      " (expected auto, ply, xyz, txt, csv, pcd, las, obj, stl or off)"));
}

std::string_view CloudFormatName(CloudFormat format) {
  switch (format) {
    case CloudFormat::kAuto: return "auto";
    case CloudFormat::kPly: return "ply";
    case CloudFormat::kXyz: return "xyz";
    case CloudFormat::kPcd: return "pcd";
    case CloudFormat::kLas: return "las";
    case CloudFormat::kObj: return "obj";
    case CloudFormat::kStl: return "stl";
    case CloudFormat::kOff: return "off";
  }
  return "auto";
}

namespace internal {

absl::Status CheckPointLimit(std::string_view name, std::uint64_t points, std::uint64_t max_points) {
  if (max_points == 0 || points <= max_points) return absl::OkStatus();
  return absl::OutOfRangeError(
      Cat(name, ": the file holds ", points, " points, more than the limit of ", max_points));
}

}  // namespace internal

absl::StatusOr<PointCloud> ParsePointCloud(std::string_view bytes, CloudFormat format,
                                           std::string_view name, CloudFileInfo* info,
                                           std::uint64_t max_points) {
  if (format == CloudFormat::kAuto) {
    format = FormatFromContent(bytes);
    if (format == CloudFormat::kAuto) format = FormatFromExtension(name);
    if (format == CloudFormat::kAuto) {
      if (bytes.empty()) return internal::Invalid(name, "empty file");
      if (!LooksLikeText(bytes)) {
        return internal::Invalid(name,
                                 "unknown point cloud format (not PLY, LAS or PCD by content, "
                                 "no known extension, and not text)");
      }
      format = CloudFormat::kXyz;
    }
  }
  if (info) *info = CloudFileInfo{format, ""};
  switch (format) {
    case CloudFormat::kPly: return internal::ParsePly(bytes, name, info, max_points);
    case CloudFormat::kXyz: return internal::ParseXyz(bytes, name, info, max_points);
    case CloudFormat::kPcd: return internal::ParsePcd(bytes, name, info, max_points);
    case CloudFormat::kLas: return internal::ParseLas(bytes, name, info, max_points);
    case CloudFormat::kObj: return internal::ParseObj(bytes, name, info, max_points);
    case CloudFormat::kStl: return internal::ParseStl(bytes, name, info, max_points);
    case CloudFormat::kOff: return internal::ParseOff(bytes, name, info, max_points);
    case CloudFormat::kAuto: break;
  }
  return internal::Invalid(name, "unknown point cloud format");
}

absl::StatusOr<PointCloud> ReadPointCloud(const std::string& path, CloudFormat format,
                                          CloudFileInfo* info, std::uint64_t max_points) {
  absl::StatusOr<internal::FileBytes> file = internal::FileBytes::Open(path);
  if (!file.ok()) return file.status();
  return ParsePointCloud(file->bytes(), format, path, info, max_points);
}

absl::StatusOr<std::string> SerializePointCloud(PointCloudView cloud, CloudFormat format,
                                                CloudEncoding encoding) {
  if (cloud.size > 0 && cloud.xyz == nullptr) {
    return absl::InvalidArgumentError("point cloud view has a null pointer");
  }
  switch (format) {
    case CloudFormat::kPly: return internal::SerializePly(cloud, encoding);
    case CloudFormat::kXyz: return internal::SerializeXyz(cloud, encoding);
    case CloudFormat::kPcd: return internal::SerializePcd(cloud, encoding);
    case CloudFormat::kLas: return internal::SerializeLas(cloud, encoding);
    case CloudFormat::kObj:
    case CloudFormat::kStl:
    case CloudFormat::kOff:
      return absl::InvalidArgumentError("OBJ, STL and OFF are read, not written: use ply, xyz, pcd or las");
    case CloudFormat::kAuto: break;
  }
  return absl::InvalidArgumentError("SerializePointCloud needs a concrete format, not auto");
}

absl::Status WritePointCloud(const std::string& path, PointCloudView cloud, CloudFormat format,
                             CloudEncoding encoding) {
  if (format == CloudFormat::kAuto) {
    format = FormatFromExtension(path);
    if (format == CloudFormat::kAuto) {
      return absl::InvalidArgumentError(internal::Cat(
          path, ": cannot tell the point cloud format from the extension (use .ply .xyz .txt .csv "
                ".pcd or .las)"));
    }
  }
  absl::StatusOr<std::string> bytes = SerializePointCloud(cloud, format, encoding);
  if (!bytes.ok()) {
    return absl::Status(bytes.status().code(), internal::Cat(path, ": ", bytes.status().message()));
  }
  return internal::WriteFileBytes(path, *bytes);
}

}  // namespace ogskel::io
