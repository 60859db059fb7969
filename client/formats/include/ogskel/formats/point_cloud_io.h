// ogskel/formats/point_cloud_io.h: reading and writing point-cloud files.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/formats/local_frame.h"

namespace ogskel::io {

// An owned cloud: interleaved float32 x, y, z relative to `origin` (see
// local_frame.h): point i is origin + (xyz[3i], xyz[3i+1], xyz[3i+2]) in the
// file's own coordinates. The readers choose the origin (ChooseOrigin) before
// any value becomes float; it is (0, 0, 0) for a cloud near 0.
struct PointCloud {
  std::vector<float> xyz;
  Origin origin{0, 0, 0};

  std::size_t size() const { return xyz.size() / 3; }
  PointCloudView view() const { return {xyz.data(), size()}; }
};

enum class CloudFormat {
  kAuto,  // from the content (magic bytes), then the file extension
  kPly,   // ascii, binary_little_endian, binary_big_endian
  kXyz,   // .xyz/.txt/.csv: whitespace or comma separated, optional header line
  kPcd,   // PCL v0.7: ascii, binary, binary_compressed
  kLas,   // ASPRS LAS 1.0-1.4, uncompressed, any point data format
  kObj,   // Wavefront OBJ mesh: its vertices (read only)
  kStl,   // STL mesh, ascii or binary: its vertices, each once (read only)
  kOff,   // OFF mesh: its vertices (read only)
};

// What each reader accepts (x, y, z only; everything else is skipped):
//  PLY  "ply" magic; ascii / binary_little_endian / binary_big_endian; property
//       types char uchar short ushort int uint float double and their aliases
//       int8 uint8 int16 uint16 int32 uint32 float32 float64; x y z found by
//       name in element "vertex", in any order among other properties (list
//       properties allowed); other elements (faces, edges, cameras, ...) may
//       come before or after the vertices. Binary float x y z as the whole row
//       is copied with one memcpy.
//  XYZ  one point per line, columns separated by spaces, tabs, commas or
//       semicolons; '#' starts a comment; blank lines skipped; an optional
//       header line (first content line not starting with a number; "//X Y Z"
//       too) whose columns named x, y, z (any case) are then used, otherwise
//       columns 1-3; extra columns ignored.
//  PCD  v0.7 (and 0.6) header: VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT
//       VIEWPOINT POINTS DATA; fields x y z of TYPE F (4/8), I or U (1/2/4/8);
//       other fields (rgb, normals, "_" padding) skipped; DATA ascii, binary
//       (row-major) or binary_compressed (LZF, field-major; see lzf.h).
//       WIDTH * HEIGHT must equal POINTS when both are given.
//  LAS  "LASF"; versions 1.0-1.4 (header sizes 227 / 235 / 375 bytes), point
//       data formats 0-10 with any record length >= the format's minimum,
//       offset to point data honoured (VLRs skipped), 1.4's 64-bit point count
//       used when set; X*scale+offset computed in double. LAZ (compression bit
//       set in the point format byte) is Unimplemented.
//  OBJ  `v x y z` lines (colours after them ignored); faces and everything
//       else ignored.
//  STL  binary (80-byte header, triangle count, 50 bytes per triangle) or
//       ascii (`vertex x y z` lines); each distinct vertex once, in order of
//       first appearance (a mesh repeats it in every triangle).
//  OFF  "OFF" (or COFF, NOFF), the counts, then one vertex per line; '#'
//       comments skipped; faces ignored.
//  kAuto: "ply\n" -> PLY, "LASF" -> LAS, first non-comment line "VERSION ..."
//       or "FIELDS ..." (or a "# .PCD" comment) -> PCD, an "OFF" line -> OFF,
//       an STL of the exact binary size or "solid ... facet" -> STL;
//       otherwise the extension (.ply .xyz .txt .csv .pts .asc .pcd .las .laz
//       .obj .stl .off); otherwise XYZ when the bytes look like text.

// ParseCloudFormat maps "ply", "xyz", "txt", "csv", "pcd", "las", "obj",
// "stl", "off", "auto" to a format; InvalidArgument otherwise.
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
// Regular files are memory-mapped (read-only; pre-populated up to 256 MiB) rather than
// copied; a 1M-point binary PLY takes a few milliseconds. The file must not
// be truncated by another process while it is being read.
//
// Coordinates: see PointCloud::origin. Double, integer (LAS, scaled) and
// text coordinates are made relative to the origin in double precision;
// float32 ones are re-centred only when the cloud lies far from 0.
//
// `max_points` > 0 limits the points a file may hold: more is OutOfRange
// ("NAME: the file holds N points, more than the limit of M"), found from the
// header (PLY, PCD, LAS) before any point is read, or after M + 1 points of
// text.
absl::StatusOr<PointCloud> ReadPointCloud(const std::string& path,
                                          CloudFormat format = CloudFormat::kAuto,
                                          CloudFileInfo* info = nullptr,
                                          std::uint64_t max_points = 0);

// ParsePointCloud parses bytes already in memory; `name` is used in error
// messages ("NAME: problem"). Never crashes or over-reads on arbitrary bytes
// (fuzzed): every count and size is checked against overflow and against the
// bytes actually present before anything is allocated, so memory stays within
// a small multiple of the input size.
absl::StatusOr<PointCloud> ParsePointCloud(std::string_view bytes, CloudFormat format,
                                           std::string_view name,
                                           CloudFileInfo* info = nullptr,
                                           std::uint64_t max_points = 0);

// Encodings a writer can produce.
enum class CloudEncoding { kBinary, kAscii, kBinaryBigEndian, kBinaryCompressed };

// WritePointCloud writes `cloud` in `format` (kAuto: from the extension;
// OBJ, STL and OFF are read only: InvalidArgument).
// PLY: binary little endian by default (kAscii, kBinaryBigEndian too); PCD:
// binary (kAscii, kBinaryCompressed too); XYZ: ascii (kBinary means the
// default and is accepted); LAS: 1.2 point format 0, offset at the centre of
// the bounding box, one power-of-ten scale fitted to the extent (at least
// 1e-7), so coordinates read back within scale / 2; non-finite coordinates are
// InvalidArgument. Ascii output uses the shortest text that reads back to the
// same float, so ascii round trips are exact too. Other encodings:
// InvalidArgument.
absl::Status WritePointCloud(const std::string& path, PointCloudView cloud,
                             CloudFormat format = CloudFormat::kAuto,
                             CloudEncoding encoding = CloudEncoding::kBinary);
absl::StatusOr<std::string> SerializePointCloud(PointCloudView cloud, CloudFormat format,
                                                CloudEncoding encoding = CloudEncoding::kBinary);

}  // namespace ogskel::io
