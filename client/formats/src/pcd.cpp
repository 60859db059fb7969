// PCD (Point Cloud Library) v0.7 (and 0.6): DATA ascii, binary (row-major,
// little endian) and binary_compressed (u32 compressed size, u32
// uncompressed size, then LZF of the field-major layout: all values of the
// first field, then of the second, ...).
#include <algorithm>
#include <cmath>

#include "common.h"
#include "formats_internal.h"
#include "ogskel/formats/lzf.h"

namespace ogskel::io::internal {
namespace {

struct Field {
  std::string name;
  std::uint64_t size = 4;
  char type = 'F';
  std::uint64_t count = 1;
  std::uint64_t offset = 0;  // bytes into a binary row
  std::uint64_t token = 0;   // first token index in an ascii row
};

enum class Data { kAscii, kBinary, kCompressed };

// The value of a binary field in double precision (exact for every type but
// 64-bit integers beyond 2^53).
inline double LoadField(const char* p, const Field& f) {
  switch (f.type) {
    case 'F': return f.size == 4 ? LoadLE<float>(p) : LoadLE<double>(p);
    case 'I':
      switch (f.size) {
        case 1: return static_cast<double>(static_cast<std::int8_t>(*p));
        case 2: return static_cast<double>(LoadLE<std::int16_t>(p));
        case 4: return static_cast<double>(LoadLE<std::int32_t>(p));
        default: return static_cast<double>(LoadLE<std::int64_t>(p));
      }
    default:
      switch (f.size) {
        case 1: return static_cast<double>(static_cast<std::uint8_t>(*p));
        case 2: return static_cast<double>(LoadLE<std::uint16_t>(p));
        case 4: return static_cast<double>(LoadLE<std::uint32_t>(p));
        default: return static_cast<double>(LoadLE<std::uint64_t>(p));
      }
  }
}

}  // namespace

bool LooksLikePcd(std::string_view bytes) {
  std::string_view rest = bytes.substr(0, 4096);
  while (!rest.empty()) {
    std::string_view line = StripSpace(NextLine(rest));
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (line.find(".PCD") != std::string_view::npos) return true;
      continue;
    }
    return line.substr(0, 8) == "VERSION " || line.substr(0, 7) == "FIELDS ";
  }
  return false;
}

absl::StatusOr<PointCloud> ParsePcd(std::string_view bytes, std::string_view name,
                                    CloudFileInfo* info, std::uint64_t max_points) {
  std::vector<Field> fields;
  std::vector<std::string_view> sizes, types, counts;
  bool have_width = false, have_height = false, have_points = false, have_data = false;
  std::uint64_t width = 0, height = 1, points = 0;
  Data data = Data::kAscii;
  std::string_view rest = bytes;
  int line_no = 0;
  while (!have_data) {
    if (rest.empty()) return Invalid(name, "PCD header has no DATA line");
    std::string_view raw = NextLine(rest);
    ++line_no;
    std::string_view line = StripSpace(raw);
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string_view> w = SplitWords(line);
    auto bad = [&](std::string_view what) {
      return Invalid(name, "PCD header line ", line_no, ": ", what, ": ", Quote(line));
    };
    std::string_view key = w[0];
    std::vector<std::string_view> args(w.begin() + 1, w.end());
    if (key == "VERSION") {
      if (args.size() != 1) return bad("expected `VERSION 0.7`");
      if (args[0] != "0.7" && args[0] != ".7" && args[0] != "0.6" && args[0] != ".6") {
        return Unsupported(name, "PCD version ", Quote(args[0]), " is not supported (0.7)");
      }
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (args.empty()) return bad("no fields");
      fields.clear();
      for (std::string_view a : args) fields.push_back(Field{std::string(a)});
    } else if (key == "SIZE") {
      sizes = args;
    } else if (key == "TYPE") {
      types = args;
    } else if (key == "COUNT") {
      counts = args;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::uint64_t v = 0;
      if (args.size() != 1 || !ParseU64(args[0], &v)) return bad("expected one non-negative integer");
      if (key == "WIDTH") width = v, have_width = true;
      if (key == "HEIGHT") height = v, have_height = true;
      if (key == "POINTS") points = v, have_points = true;
    } else if (key == "VIEWPOINT") {
      if (args.size() != 7) return bad("expected 7 numbers (tx ty tz qw qx qy qz)");
      for (std::string_view a : args) {
        double d;
        if (!ParseDouble(a, &d)) return bad("not a number");
      }
    } else if (key == "DATA") {
      if (args.size() != 1) return bad("expected `DATA ascii|binary|binary_compressed`");
      if (args[0] == "ascii") {
        data = Data::kAscii;
      } else if (args[0] == "binary") {
        data = Data::kBinary;
      } else if (args[0] == "binary_compressed") {
        data = Data::kCompressed;
      } else {
        return Unsupported(name, "PCD DATA ", Quote(args[0]), " is not supported (ascii, binary, binary_compressed)");
      }
      have_data = true;
    } else {
      return bad("unknown keyword");
    }
  }
  const std::size_t data_offset = bytes.size() - rest.size();
  if (fields.empty()) return Invalid(name, "PCD header has no FIELDS line");
  const std::size_t nf = fields.size();
  if (sizes.size() != nf) return Invalid(name, "PCD header: SIZE has ", sizes.size(), " entries for ", nf, " fields");
  if (types.size() != nf) return Invalid(name, "PCD header: TYPE has ", types.size(), " entries for ", nf, " fields");
  if (!counts.empty() && counts.size() != nf) {
    return Invalid(name, "PCD header: COUNT has ", counts.size(), " entries for ", nf, " fields");
  }
  std::uint64_t step = 0, tokens = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    Field& f = fields[i];
    if (!ParseU64(sizes[i], &f.size) || (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8)) {
      return Invalid(name, "PCD field ", f.name, ": SIZE ", Quote(sizes[i]), " is not 1, 2, 4 or 8");
    }
    if (types[i].size() != 1 || (types[i][0] != 'F' && types[i][0] != 'I' && types[i][0] != 'U')) {
      return Invalid(name, "PCD field ", f.name, ": TYPE ", Quote(types[i]), " is not F, I or U");
    }
    f.type = types[i][0];
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      return Invalid(name, "PCD field ", f.name, ": float of SIZE ", f.size, " (only 4 or 8)");
    }
    if (!counts.empty() && (!ParseU64(counts[i], &f.count) || f.count == 0)) {
      return Invalid(name, "PCD field ", f.name, ": COUNT ", Quote(counts[i]), " is not a positive integer");
    }
    f.offset = step;
    f.token = tokens;
    std::uint64_t bytes_of_field = 0;
    if (!MulU64(f.size, f.count, &bytes_of_field) || !AddU64(step, bytes_of_field, &step) ||
        !AddU64(tokens, f.count, &tokens)) {
      return Invalid(name, "PCD header: point size overflows");
    }
  }
  std::uint64_t wh = 0;
  if (have_width && !MulU64(width, have_height ? height : 1, &wh)) {
    return Invalid(name, "PCD header: WIDTH * HEIGHT overflows");
  }
  if (have_points) {
    if (have_width && wh != points) {
      return Invalid(name, "PCD header: WIDTH * HEIGHT = ", wh, " does not match POINTS ", points);
    }
  } else if (have_width) {
    points = wh;
  } else {
    return Invalid(name, "PCD header has neither POINTS nor WIDTH");
  }
  const Field* axis[3] = {nullptr, nullptr, nullptr};
  for (const Field& f : fields) {
    for (int a = 0; a < 3; ++a) {
      if (!axis[a] && f.name == std::string(1, static_cast<char>('x' + a))) axis[a] = &f;
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!axis[a]) return Invalid(name, "PCD has no field ", std::string(1, static_cast<char>('x' + a)));
  }
  if (info) {
    info->format = CloudFormat::kPcd;
    info->variant = data == Data::kAscii ? "ascii" : data == Data::kBinary ? "binary" : "binary_compressed";
  }

  if (absl::Status s = CheckPointLimit(name, points, max_points); !s.ok()) return s;
  PointCloud cloud;
  const std::string_view body = bytes.substr(data_offset);
  if (data == Data::kAscii) {
    // Text is read in double precision and made relative to the origin
    // (local_frame.h) before it becomes float.
    std::vector<double> wide;
    std::uint64_t cap = body.size() / (2 * std::max<std::uint64_t>(1, tokens)) + 1;
    wide.reserve(static_cast<std::size_t>(std::min(points, cap)) * 3);
    std::size_t pos = 0;
    for (std::uint64_t i = 0; i < points; ++i) {
      double v[3] = {0, 0, 0};
      for (std::uint64_t t = 0; t < tokens; ++t) {
        while (pos < body.size() && IsSpace(body[pos])) ++pos;
        std::size_t b = pos;
        while (pos < body.size() && !IsSpace(body[pos])) ++pos;
        if (pos == b) {
          return Invalid(name, "PCD ascii data truncated: header announces ", points,
                         " points, the file ends in point ", i);
        }
        for (int a = 0; a < 3; ++a) {
          if (axis[a]->token == t) {
            std::string_view tok = body.substr(b, pos - b);
            if (!ParseDouble(tok, &v[a])) {
              return Invalid(name, "PCD point ", i, ": ", axis[a]->name, " is not a number: ", Quote(tok));
            }
          }
        }
      }
      wide.insert(wide.end(), v, v + 3);
    }
    ReserveFloats(&cloud.xyz, wide.size());
    cloud.xyz.resize(wide.size());
    cloud.origin = LocalizeDoubles(wide.data(), wide.size() / 3, cloud.xyz.data());
    return cloud;
  }

  std::uint64_t need = 0;
  if (!MulU64(points, step, &need)) return Invalid(name, "PCD header: POINTS * point size overflows");
  std::string decompressed;
  std::string_view rows;
  if (data == Data::kBinary) {
    if (need > body.size()) {
      return Invalid(name, "PCD binary data truncated: header announces ", points, " points of ", step,
                     " bytes, file has ", body.size(), " bytes after the header");
    }
    rows = body.substr(0, static_cast<std::size_t>(need));
  } else {
    if (body.size() < 8) {
      return Invalid(name, "PCD binary_compressed data truncated: no room for the two sizes");
    }
    std::uint64_t csize = LoadLE<std::uint32_t>(body.data());
    std::uint64_t usize = LoadLE<std::uint32_t>(body.data() + 4);
    if (csize > body.size() - 8) {
      return Invalid(name, "PCD binary_compressed data truncated: ", csize, " compressed bytes announced, ",
                     body.size() - 8, " in the file");
    }
    if (usize != need) {
      return Invalid(name, "PCD binary_compressed: uncompressed size ", usize, " does not match ", points,
                     " points of ", step, " bytes");
    }
    // LZF expands at most 88x (3 bytes for 264): refuse sizes no stream could give.
    if (usize > csize * 88) {
      return Invalid(name, "PCD binary_compressed: ", csize, " compressed bytes cannot expand to ", usize);
    }
    absl::StatusOr<std::string> out =
        LzfDecompress(body.substr(8, static_cast<std::size_t>(csize)), static_cast<std::size_t>(usize));
    if (!out.ok()) return Invalid(name, "PCD binary_compressed: ", out.status().message());
    decompressed = std::move(*out);
    rows = decompressed;
  }
  const std::size_t n = static_cast<std::size_t>(points);
  ReserveFloats(&cloud.xyz, 3 * n);
  cloud.xyz.resize(3 * n);
  float* dst = cloud.xyz.data();
  // Float32 coordinates are copied as they are (and re-centred only when far
  // from 0); others are collected in double precision and made relative to
  // the origin before they become float.
  bool floats = true;
  for (int a = 0; a < 3; ++a) floats = floats && axis[a]->type == 'F' && axis[a]->size == 4;
  std::vector<double> wide(floats ? 0 : 3 * n);
  auto store = [&](std::size_t i, double v) {
    if (floats) {
      dst[i] = static_cast<float>(v);  // exact: v came from a float
    } else {
      wide[i] = v;
    }
  };
  if (data == Data::kBinary) {
    const bool fast = axis[0]->type == 'F' && axis[0]->size == 4 && axis[1] == axis[0] + 1 &&
                      axis[2] == axis[0] + 2 && axis[0]->count == 1 && axis[1]->count == 1 &&
                      axis[1]->type == 'F' && axis[1]->size == 4 && axis[2]->type == 'F' &&
                      axis[2]->size == 4;
    const char* p = rows.data();
    const std::size_t st = static_cast<std::size_t>(step);
    if (fast && st == 12) {
      if (n) std::memcpy(dst, p, 12 * n);
    } else if (fast) {
      const std::size_t o = static_cast<std::size_t>(axis[0]->offset);
      for (std::size_t i = 0; i < n; ++i, p += st) std::memcpy(dst + 3 * i, p + o, 12);
    } else {
      for (std::size_t i = 0; i < n; ++i, p += st) {
        for (int a = 0; a < 3; ++a) store(3 * i + a, LoadField(p + axis[a]->offset, *axis[a]));
      }
    }
  } else {
    // Field-major: field f's values start after all points' values of the fields before it.
    for (int a = 0; a < 3; ++a) {
      const Field& f = *axis[a];
      const std::size_t block = static_cast<std::size_t>(f.offset) * n;  // <= need
      const std::size_t fstep = static_cast<std::size_t>(f.size * f.count);
      const char* p = rows.data() + block;
      for (std::size_t i = 0; i < n; ++i, p += fstep) store(3 * i + a, LoadField(p, f));
    }
  }
  cloud.origin = floats ? LocalizeFloats(dst, n) : LocalizeDoubles(wide.data(), n, dst);
  return cloud;
}

absl::StatusOr<std::string> SerializePcd(PointCloudView cloud, CloudEncoding encoding) {
  std::string_view data;
  switch (encoding) {
    case CloudEncoding::kBinary: data = "binary"; break;
    case CloudEncoding::kAscii: data = "ascii"; break;
    case CloudEncoding::kBinaryCompressed: data = "binary_compressed"; break;
    case CloudEncoding::kBinaryBigEndian:
      return absl::InvalidArgumentError("PCD has no big-endian encoding");
  }
  const std::size_t n = cloud.size;
  std::string out = Cat("# .PCD v0.7 - Point Cloud Data file format (written by ogskel)\nVERSION 0.7\n"
                        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH ",
                        n, "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS ", n, "\nDATA ", data, "\n");
  if (encoding == CloudEncoding::kAscii) {
    for (std::size_t i = 0; i < n; ++i) {
      const float* p = cloud.point(i);
      AppendFloat(&out, p[0]);
      out += ' ';
      AppendFloat(&out, p[1]);
      out += ' ';
      AppendFloat(&out, p[2]);
      out += '\n';
    }
    return out;
  }
  if (encoding == CloudEncoding::kBinary) {
    if (n) out.append(reinterpret_cast<const char*>(cloud.xyz), 12 * n);
    return out;
  }
  if (12 * static_cast<std::uint64_t>(n) > 0xffffffffu) {
    return absl::InvalidArgumentError("PCD binary_compressed holds at most 4 GiB of point data");
  }
  std::string planar(12 * n, '\0');
  for (std::size_t a = 0; a < 3; ++a) {
    char* dst = planar.data() + 4 * n * a;
    for (std::size_t i = 0; i < n; ++i) std::memcpy(dst + 4 * i, cloud.xyz + 3 * i + a, 4);
  }
  std::string packed = LzfCompress(planar);
  if (packed.size() > 0xffffffffu) return absl::InvalidArgumentError("PCD compressed data too large");
  AppendLE<std::uint32_t>(&out, static_cast<std::uint32_t>(packed.size()));
  AppendLE<std::uint32_t>(&out, static_cast<std::uint32_t>(planar.size()));
  out += packed;
  return out;
}

}  // namespace ogskel::io::internal
