// ogskel/formats/point_cloud_io.h: reading and writing point-cloud files.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/point_cloud.h"

namespace ogskel::io {

// An owned cloud: interleaved float32 x, y, z.
struct PointCloud {
  std::vector<float> xyz;

  std::size_t size() const { return xyz.size() / 3; }
  PointCloudView view() const { return {xyz.data(), size()}; }
};

enum class CloudFormat {
  kAuto,  // from the content (magic bytes), then the file extension
  kPly,   // ascii, binary_little_endian, binary_big_endian
  kXyz,   // .xyz/.txt/.csv: whitespace or comma separated, optional header line
  kPcd,   // PCL v0.7: ascii, binary, binary_compressed
  kLas,   // ASPRS LAS 1.0-1.4, uncompressed, any point data format
};

// ParseCloudFormat maps "ply", "xyz", "txt", "csv", "pcd", "las", "auto" to a
// format; InvalidArgument otherwise.
absl::StatusOr<CloudFormat> ParseCloudFormat(std::string_view name);
std::string_view CloudFormatName(CloudFormat format);

// What a reader found besides the points, for `ogskel info`.
struct CloudFileInfo {
  CloudFormat format = CloudFormat::kAuto;
  std::string variant;  // e.g. "binary_little_endian", "ascii", "binary_compressed", "LAS 1.2 format 3"
};

// ReadPointCloud reads a whole file. Errors name the file and the problem
// (NotFound, InvalidArgument for malformed or truncated content, Unimplemented
// for unsupported variants such as compressed LAZ). Values are converted to
// float32; non-finite values are kept (the core rejects them with the index).
absl::StatusOr<PointCloud> ReadPointCloud(const std::string& path,
                                          CloudFormat format = CloudFormat::kAuto,
                                          CloudFileInfo* info = nullptr);

// ParsePointCloud parses bytes already in memory; `name` is used in error
// messages. Never crashes or over-reads on arbitrary bytes (fuzzed).
absl::StatusOr<PointCloud> ParsePointCloud(std::string_view bytes, CloudFormat format,
                                           std::string_view name,
                                           CloudFileInfo* info = nullptr);

// Encodings a writer can produce.
enum class CloudEncoding { kBinary, kAscii, kBinaryBigEndian, kBinaryCompressed };

// WritePointCloud writes `cloud` in `format` (kAuto: from the extension).
// PLY: binary little endian by default; PCD: binary; XYZ: ascii; LAS: 1.2
// point format 0 with a scale fitted to the extent.
absl::Status WritePointCloud(const std::string& path, PointCloudView cloud,
                             CloudFormat format = CloudFormat::kAuto,
                             CloudEncoding encoding = CloudEncoding::kBinary);
absl::StatusOr<std::string> SerializePointCloud(PointCloudView cloud, CloudFormat format,
                                                CloudEncoding encoding = CloudEncoding::kBinary);

}  // namespace ogskel::io
