// ASPRS LAS 1.0-1.4, uncompressed, point data formats 0-10. Only X, Y, Z (the
// first 12 bytes of every record) are read; scale and offset are applied in
// double precision, then rounded to float. LAZ (the compression bit 0x80 or
// 0x40 set in the point format byte) is Unimplemented.
#include <array>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common.h"
#include "formats_internal.h"

namespace ogskel::io::internal {
namespace {

// Minimum record length of point data formats 0..10.
constexpr std::uint16_t kMinRecord[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
constexpr std::size_t kHeader12 = 227;  // LAS 1.0-1.2
constexpr std::size_t kHeader13 = 235;
constexpr std::size_t kHeader14 = 375;

}  // namespace

absl::StatusOr<PointCloud> ParseLas(std::string_view bytes, std::string_view name,
                                    CloudFileInfo* info, std::uint64_t max_points) {
  if (bytes.substr(0, 4) != "LASF") return Invalid(name, "not a LAS file: it does not start with \"LASF\"");
  if (bytes.size() < kHeader12) {
    return Invalid(name, "LAS header truncated: file has ", bytes.size(), " bytes, a header needs ",
                   kHeader12);
  }
  const char* h = bytes.data();
  const unsigned major = static_cast<std::uint8_t>(h[24]);
  const unsigned minor = static_cast<std::uint8_t>(h[25]);
  if (major != 1 || minor > 4) {
    return Unsupported(name, "LAS version ", major, ".", minor, " is not supported (1.0 to 1.4)");
  }
  const std::size_t header_size = LoadLE<std::uint16_t>(h + 94);
  const std::size_t min_header = minor <= 2 ? kHeader12 : minor == 3 ? kHeader13 : kHeader14;
  if (header_size < min_header) {
    return Invalid(name, "LAS header size ", header_size, " is below the ", min_header, " bytes of LAS 1.",
                   minor);
  }
  if (header_size > bytes.size()) {
    return Invalid(name, "LAS header truncated: header size ", header_size, ", file has ", bytes.size(),
                   " bytes");
  }
  const std::uint64_t data_offset = LoadLE<std::uint32_t>(h + 96);
  if (data_offset < header_size) {
    return Invalid(name, "LAS offset to point data ", data_offset, " is inside the ", header_size,
                   "-byte header");
  }
  if (data_offset > bytes.size()) {
    return Invalid(name, "LAS offset to point data ", data_offset, " is beyond the end of the file (",
                   bytes.size(), " bytes)");
  }
  const unsigned format_byte = static_cast<std::uint8_t>(h[104]);
  if (format_byte & 0xC0) {
    return Unsupported(name, "LAZ (compressed LAS, point format byte ", format_byte,
                       ") is not supported; decompress it first, e.g. `laszip -i in.laz -o out.las`");
  }
  const unsigned format = format_byte;
  if (format > 10) return Unsupported(name, "LAS point data format ", format, " is not supported (0 to 10)");
  const std::size_t record = LoadLE<std::uint16_t>(h + 105);
  if (record < kMinRecord[format]) {
    return Invalid(name, "LAS point record length ", record, " is below the ", kMinRecord[format],
                   " bytes of point format ", format);
  }
  std::uint64_t count = LoadLE<std::uint32_t>(h + 107);
  if (minor >= 4) {
    std::uint64_t count64 = LoadLE<std::uint64_t>(h + 247);
    if (count64 != 0) count = count64;
  }
  double scale[3], offset[3];
  for (int a = 0; a < 3; ++a) {
    scale[a] = LoadLE<double>(h + 131 + 8 * a);
    offset[a] = LoadLE<double>(h + 155 + 8 * a);
    if (!std::isfinite(scale[a]) || scale[a] == 0 || !std::isfinite(offset[a])) {
      return Invalid(name, "LAS ", a == 0 ? "x" : a == 1 ? "y" : "z", " scale ", scale[a],
                     " / offset ", offset[a], " is not usable");
    }
  }
  const std::size_t avail = bytes.size() - static_cast<std::size_t>(data_offset);
  std::uint64_t need = 0;
  if (!MulU64(count, record, &need) || need > avail) {
    return Invalid(name, "LAS point data truncated: header announces ", count, " points of ", record,
                   " bytes, file has ", avail, " bytes after the offset to point data");
  }
  if (info) {
    info->format = CloudFormat::kLas;
    info->variant = Cat("LAS ", major, ".", minor, " format ", format);
  }
  if (absl::Status s = CheckPointLimit(name, count, max_points); !s.ok()) return s;
  PointCloud cloud;
  const std::size_t n = static_cast<std::size_t>(count);
  const char* const first = bytes.data() + data_offset;
  // The origin comes from a first pass over the points (in double
  // precision), and each point is made relative to it in double before it
  // becomes float: georeferenced scans keep their millimetres. Both passes
  // compute the same double X * scale + offset, and subtract the origin
  // from it (exact: the points lie within a factor of 2 of the origin), as
  // LocalizeDoubles does. Folding the origin into the offset first rounds
  // differently where a double's step is a whole unit (near 2^53): a point
  // could land a unit away from the origin, and its float re-read would
  // move it again.
  const auto value = [&](const char* record_start, int axis) {
    return LoadLE<std::int32_t>(record_start + 4 * axis) * scale[axis] + offset[axis];
  };
  OriginFinder finder;
  {
    const char* p = first;
    for (std::size_t i = 0; i < n; ++i, p += record) {
      for (int a = 0; a < 3; ++a) finder.Add(a, value(p, a));
    }
  }
  cloud.origin = finder.Choose();
  ReserveFloats(&cloud.xyz, 3 * n);
  cloud.xyz.resize(3 * n);
  const char* p = first;
  float* dst = cloud.xyz.data();
  for (std::size_t i = 0; i < n; ++i, p += record, dst += 3) {
    for (int a = 0; a < 3; ++a) dst[a] = ToLocal(value(p, a), cloud.origin[a]);
  }
  return cloud;
}

absl::StatusOr<std::string> SerializeLas(PointCloudView cloud, CloudEncoding encoding) {
  if (encoding != CloudEncoding::kBinary) {
    return absl::InvalidArgumentError("LAS is written as binary LAS 1.2 point format 0 only");
  }
  const std::size_t n = cloud.size;
  if (n > 0xffffffffu) return absl::InvalidArgumentError("LAS 1.2 holds at most 4294967295 points");
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const float* q = cloud.point(i);
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(q[a])) {
        return absl::InvalidArgumentError(
            Cat("LAS cannot store non-finite coordinates (point ", i, ")"));
      }
      if (i == 0 || q[a] < lo[a]) lo[a] = q[a];
      if (i == 0 || q[a] > hi[a]) hi[a] = q[a];
    }
  }
  // One scale, a power of ten, keeping every |X| below 1e9 < 2^31.
  double half = 0, offset[3];
  for (int a = 0; a < 3; ++a) {
    offset[a] = 0.5 * (lo[a] + hi[a]);
    half = std::max(half, 0.5 * (hi[a] - lo[a]));
  }
  double scale = std::pow(10.0, std::ceil(std::log10(std::max(half / 1e9, 1e-7))));
  if (half / scale >= 2e9) scale *= 10;  // log10 rounding at the edge

  std::string out(kHeader12, '\0');
  char* h = out.data();
  std::memcpy(h, "LASF", 4);
  h[24] = 1;
  h[25] = 2;
  std::memcpy(h + 26, "ogskel", 6);
  std::memcpy(h + 58, "ogskel formats", 14);
  Store<std::uint16_t>(h + 94, static_cast<std::uint16_t>(kHeader12), false);
  Store<std::uint32_t>(h + 96, static_cast<std::uint32_t>(kHeader12), false);
  Store<std::uint32_t>(h + 100, 0, false);  // no VLRs
  h[104] = 0;                               // point format 0
  Store<std::uint16_t>(h + 105, 20, false);
  Store<std::uint32_t>(h + 107, static_cast<std::uint32_t>(n), false);
  Store<std::uint32_t>(h + 111, static_cast<std::uint32_t>(n), false);  // all first returns
  for (int a = 0; a < 3; ++a) {
    Store<double>(h + 131 + 8 * a, scale, false);
    Store<double>(h + 155 + 8 * a, offset[a], false);
    Store<double>(h + 179 + 16 * a, hi[a], false);
    Store<double>(h + 187 + 16 * a, lo[a], false);
  }
  out.resize(kHeader12 + 20 * n);
  char* p = out.data() + kHeader12;
  for (std::size_t i = 0; i < n; ++i, p += 20) {
    const float* q = cloud.point(i);
    for (int a = 0; a < 3; ++a) {
      double x = std::nearbyint((static_cast<double>(q[a]) - offset[a]) / scale);
      x = std::clamp(x, -2147483647.0, 2147483647.0);
      Store<std::int32_t>(p + 4 * a, static_cast<std::int32_t>(x), false);
    }
    p[14] = 0x09;  // return 1 of 1
  }
  return out;
}

}  // namespace ogskel::io::internal
