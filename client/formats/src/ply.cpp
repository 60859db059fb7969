// PLY (Stanford polygon format): ascii, binary_little_endian, binary_big_endian.
#include "ply.h"

#include <algorithm>
#include <cstring>

#include "common.h"
#include "formats_internal.h"

namespace ogskel::io::internal {
namespace {

struct TypeName {
  std::string_view name;
  PlyType type;
};
constexpr TypeName kTypeNames[] = {
    {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
    {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
    {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
    {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
    {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
    {"float64", PlyType::kFloat64},
};

bool ParseType(std::string_view s, PlyType* type) {
  for (const TypeName& t : kTypeNames) {
    if (t.name == s) {
      *type = t.type;
      return true;
    }
  }
  return false;
}

bool IsIntegral(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

std::string Plural(std::string_view element) {
  if (element == "vertex") return "vertices";
  return Cat(element, "s");
}

// Value of a binary scalar as T.
template <typename T>
inline T LoadAs(const char* p, PlyType type, bool big) {
  switch (type) {
    case PlyType::kInt8: return static_cast<T>(static_cast<std::int8_t>(*p));
    case PlyType::kUint8: return static_cast<T>(static_cast<std::uint8_t>(*p));
    case PlyType::kInt16: return static_cast<T>(Load<std::int16_t>(p, big));
    case PlyType::kUint16: return static_cast<T>(Load<std::uint16_t>(p, big));
    case PlyType::kInt32: return static_cast<T>(Load<std::int32_t>(p, big));
    case PlyType::kUint32: return static_cast<T>(Load<std::uint32_t>(p, big));
    case PlyType::kFloat32: return static_cast<T>(Load<float>(p, big));
    case PlyType::kFloat64:
      if constexpr (sizeof(T) == 4) {
        return NarrowToFloat(Load<double>(p, big));
      } else {
        return Load<double>(p, big);
      }
  }
  return T{};
}

// A list length; false when negative.
inline bool LoadCount(const char* p, PlyType type, bool big, std::uint64_t* count) {
  std::int64_t v = 0;
  switch (type) {
    case PlyType::kInt8: v = static_cast<std::int8_t>(*p); break;
    case PlyType::kUint8: v = static_cast<std::uint8_t>(*p); break;
    case PlyType::kInt16: v = Load<std::int16_t>(p, big); break;
    case PlyType::kUint16: v = Load<std::uint16_t>(p, big); break;
    case PlyType::kInt32: v = Load<std::int32_t>(p, big); break;
    case PlyType::kUint32: v = Load<std::uint32_t>(p, big); break;
    default: return false;
  }
  if (v < 0) return false;
  *count = static_cast<std::uint64_t>(v);
  return true;
}

}  // namespace

std::size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8: return 1;
    case PlyType::kInt16:
    case PlyType::kUint16: return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 1;
}

std::string_view PlyEncodingName(PlyEncoding encoding) {
  switch (encoding) {
    case PlyEncoding::kAscii: return "ascii";
    case PlyEncoding::kBinaryLittleEndian: return "binary_little_endian";
    case PlyEncoding::kBinaryBigEndian: return "binary_big_endian";
  }
  return "ascii";
}

int PlyElement::Find(std::string_view prop_name) const {
  for (std::size_t i = 0; i < properties.size(); ++i) {
    if (properties[i].name == prop_name) return static_cast<int>(i);
  }
  return -1;
}

int PlyHeader::Find(std::string_view element_name) const {
  for (std::size_t i = 0; i < elements.size(); ++i) {
    if (elements[i].name == element_name) return static_cast<int>(i);
  }
  return -1;
}

bool HasPlyMagic(std::string_view bytes) {
  return bytes.substr(0, 4) == "ply\n" || bytes.substr(0, 5) == "ply\r\n";
}

absl::StatusOr<PlyHeader> ParsePlyHeader(std::string_view bytes, std::string_view name) {
  if (!HasPlyMagic(bytes)) return Invalid(name, "not a PLY file: it does not start with \"ply\"");
  PlyHeader h;
  std::string_view rest = bytes;
  NextLine(rest);  // "ply"
  bool have_format = false;
  int line_no = 1;
  for (;;) {
    if (rest.empty()) return Invalid(name, "PLY header has no end_header line");
    std::string_view line = NextLine(rest);
    ++line_no;
    std::vector<std::string_view> w = SplitWords(line);
    if (w.empty()) continue;
    auto bad = [&](std::string_view what) {
      return Invalid(name, "PLY header line ", line_no, ": ", what, ": ", Quote(line));
    };
    if (w[0] == "end_header") {
      if (w.size() != 1) return bad("unexpected words after end_header");
      break;
    }
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (have_format) return bad("second format line");
      if (w.size() != 3) return bad("expected `format <encoding> 1.0`");
      if (w[1] == "ascii") {
        h.encoding = PlyEncoding::kAscii;
      } else if (w[1] == "binary_little_endian") {
        h.encoding = PlyEncoding::kBinaryLittleEndian;
      } else if (w[1] == "binary_big_endian") {
        h.encoding = PlyEncoding::kBinaryBigEndian;
      } else {
        return bad("unknown encoding");
      }
      if (w[2] != "1.0" && w[2] != "1") {
        return Unsupported(name, "PLY version ", Quote(w[2]), " is not supported (only 1.0)");
      }
      have_format = true;
      continue;
    }
    if (w[0] == "element") {
      if (w.size() != 3) return bad("expected `element <name> <count>`");
      PlyElement e;
      e.name = std::string(w[1]);
      if (!ParseU64(w[2], &e.count)) return bad("element count is not a non-negative integer");
      h.elements.push_back(std::move(e));
      continue;
    }
    if (w[0] == "property") {
      if (h.elements.empty()) return bad("property before any element");
      PlyElement& e = h.elements.back();
      PlyProperty p;
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5) return bad("expected `property list <count type> <item type> <name>`");
        p.is_list = true;
        if (!ParseType(w[2], &p.count_type)) return bad("unknown list count type");
        if (!IsIntegral(p.count_type)) return bad("list count type must be an integer type");
        if (!ParseType(w[3], &p.type)) return bad("unknown list item type");
        p.name = std::string(w[4]);
        e.has_list = true;
      } else {
        if (w.size() != 3) return bad("expected `property <type> <name>`");
        if (!ParseType(w[1], &p.type)) return bad("unknown property type");
        p.name = std::string(w[2]);
        e.row_size += PlyTypeSize(p.type);  // at most 8 per header line: no overflow
      }
      e.properties.push_back(std::move(p));
      continue;
    }
    return bad("unknown keyword");
  }
  if (!have_format) return Invalid(name, "PLY header has no format line");
  h.data_offset = bytes.size() - rest.size();
  return h;
}

PlyBodyReader::PlyBodyReader(std::string_view bytes, const PlyHeader& header,
                             std::string_view name)
    : bytes_(bytes), header_(header), name_(name), pos_(header.data_offset) {
  line_ += static_cast<std::uint64_t>(
      std::count(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(pos_), '\n'));
}

absl::Status PlyBodyReader::Truncated(const PlyElement& e, std::uint64_t row) const {
  if (header_.encoding == PlyEncoding::kAscii && pos_ < bytes_.size()) {
    return RowError(e, row, Cat("too few values for the ", e.properties.size(), " properties of ",
                                e.name, " (a missing column?)"));
  }
  return Invalid(name_, e.name, " data truncated: header announces ", e.count, " ",
                 Plural(e.name), ", the file ends in ", e.name, " ", row);
}

absl::Status PlyBodyReader::RowError(const PlyElement& e, std::uint64_t row,
                                     std::string_view what) const {
  return Invalid(name_, "line ", line_, " (", e.name, " ", row, "): ", what);
}

bool PlyBodyReader::NextToken(std::string_view* token) {
  const std::size_t n = bytes_.size();
  std::size_t p = pos_;
  while (p < n && bytes_[p] != '\n' && IsSpace(bytes_[p])) ++p;
  std::size_t start = p;
  while (p < n && !IsSpace(bytes_[p])) ++p;
  pos_ = p;
  if (p == start) return false;
  *token = bytes_.substr(start, p - start);
  return true;
}

bool PlyBodyReader::BeginRow() {
  const std::size_t n = bytes_.size();
  while (pos_ < n && IsSpace(bytes_[pos_])) {
    if (bytes_[pos_] == '\n') ++line_;
    ++pos_;
  }
  return pos_ < n;
}

absl::Status PlyBodyReader::EndRow(const PlyElement& e, std::uint64_t row) {
  std::string_view extra;
  if (NextToken(&extra)) {
    return RowError(e, row, Cat("more values than the ", e.properties.size(), " properties of ",
                                e.name, ": ", Quote(extra), " (an extra column?)"));
  }
  if (pos_ < bytes_.size()) {  // at the '\n'
    ++pos_;
    ++line_;
  }
  return absl::OkStatus();
}

absl::Status PlyBodyReader::SkipListItems(const PlyElement& e, const PlyProperty& p,
                                          std::uint64_t row) {
  const bool big = header_.encoding == PlyEncoding::kBinaryBigEndian;
  if (header_.encoding == PlyEncoding::kAscii) {
    std::string_view tok;
    if (!NextToken(&tok)) return Truncated(e, row);
    std::uint64_t count = 0;
    if (!ParseU64(tok, &count)) {
      return RowError(e, row, Cat("list ", p.name, ": bad length ", Quote(tok)));
    }
    for (std::uint64_t i = 0; i < count; ++i) {
      if (!NextToken(&tok)) return Truncated(e, row);
    }
    return absl::OkStatus();
  }
  std::size_t cs = PlyTypeSize(p.count_type);
  if (bytes_.size() - pos_ < cs) return Truncated(e, row);
  std::uint64_t count = 0;
  if (!LoadCount(bytes_.data() + pos_, p.count_type, big, &count)) {
    return Invalid(name_, e.name, " ", row, ": list ", p.name, " has a negative length");
  }
  pos_ += cs;
  std::uint64_t bytes = 0;
  if (!MulU64(count, PlyTypeSize(p.type), &bytes) || bytes > bytes_.size() - pos_) {
    return Truncated(e, row);
  }
  pos_ += static_cast<std::size_t>(bytes);
  return absl::OkStatus();
}

absl::Status PlyBodyReader::Skip(const PlyElement& e) {
  if (e.properties.empty() || e.count == 0) return absl::OkStatus();
  if (header_.encoding != PlyEncoding::kAscii && !e.has_list) {
    std::uint64_t need = 0;
    std::size_t left = bytes_.size() - pos_;
    if (!MulU64(e.count, e.row_size, &need) || need > left) {
      return Invalid(name_, e.name, " data truncated: header announces ", e.count, " ",
                     Plural(e.name), " of ", e.row_size, " bytes, ", left,
                     " bytes are left in the file");
    }
    pos_ += static_cast<std::size_t>(need);
    return absl::OkStatus();
  }
  // Every row consumes at least one byte or token, so this loop ends at the
  // end of the data at the latest.
  const bool ascii = header_.encoding == PlyEncoding::kAscii;
  for (std::uint64_t row = 0; row < e.count; ++row) {
    if (ascii && !BeginRow()) return Truncated(e, row);
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) {
        absl::Status s = SkipListItems(e, p, row);
        if (!s.ok()) return s;
      } else if (ascii) {
        std::string_view tok;
        if (!NextToken(&tok)) return Truncated(e, row);
      } else {
        std::size_t sz = PlyTypeSize(p.type);
        if (bytes_.size() - pos_ < sz) return Truncated(e, row);
        pos_ += sz;
      }
    }
    if (ascii) {
      if (absl::Status s = EndRow(e, row); !s.ok()) return s;
    }
  }
  return absl::OkStatus();
}

absl::Status PlyBodyReader::SkipTo(int element) {
  while (next_element_ < element) {
    absl::Status s = Skip(header_.elements[static_cast<std::size_t>(next_element_)]);
    if (!s.ok()) return s;
    ++next_element_;
  }
  return absl::OkStatus();
}

template <typename T>
absl::Status PlyBodyReader::ReadBinaryFixed(const PlyElement& e, const std::vector<int>& props,
                                            std::vector<T>* out) {
  const bool big = header_.encoding == PlyEncoding::kBinaryBigEndian;
  const std::size_t left = bytes_.size() - pos_;
  std::uint64_t need = 0;
  if (!MulU64(e.count, e.row_size, &need) || need > left) {
    std::string where = pos_ == header_.data_offset
                            ? Cat("file has ", left, " bytes after the header")
                            : Cat("file has ", left, " bytes left for them");
    return Invalid(name_, e.name, " data truncated: header announces ", e.count, " ",
                   Plural(e.name), " of ", e.row_size, " bytes, ", where);
  }
  const std::size_t k = props.size();
  const std::size_t n = static_cast<std::size_t>(e.count);
  // n * row_size <= file size and k <= row_size: no overflow.
  if constexpr (sizeof(T) == 4) ReserveFloats(out, n * k);
  out->resize(n * k);
  std::vector<std::size_t> offset(k);
  std::vector<PlyType> type(k);
  for (std::size_t j = 0; j < k; ++j) {
    std::size_t off = 0;
    for (int q = 0; q < props[j]; ++q) off += PlyTypeSize(e.properties[static_cast<std::size_t>(q)].type);
    offset[j] = off;
    type[j] = e.properties[static_cast<std::size_t>(props[j])].type;
  }
  const char* base = bytes_.data() + pos_;
  const std::size_t stride = static_cast<std::size_t>(e.row_size);
  T* dst = out->data();
  bool all_native = true;
  constexpr PlyType kNative = sizeof(T) == 4 ? PlyType::kFloat32 : PlyType::kFloat64;
  for (std::size_t j = 0; j < k; ++j) all_native = all_native && type[j] == kNative;
  bool contiguous = all_native && !big && stride == k * sizeof(T);
  for (std::size_t j = 0; j < k && contiguous; ++j) contiguous = offset[j] == j * sizeof(T);
  if (contiguous) {
    // The fast path: the rows are exactly the values wanted.
    if (n > 0) std::memcpy(dst, base, n * stride);
  } else if (all_native && k == 3) {
    const std::size_t o0 = offset[0], o1 = offset[1], o2 = offset[2];
    for (std::size_t i = 0; i < n; ++i, base += stride, dst += 3) {
      dst[0] = Load<T>(base + o0, big);
      dst[1] = Load<T>(base + o1, big);
      dst[2] = Load<T>(base + o2, big);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i, base += stride) {
      for (std::size_t j = 0; j < k; ++j) *dst++ = LoadAs<T>(base + offset[j], type[j], big);
    }
  }
  pos_ += static_cast<std::size_t>(need);
  return absl::OkStatus();
}

template <typename T>
absl::Status PlyBodyReader::ReadBinaryVariable(const PlyElement& e, const std::vector<int>& props,
                                               std::vector<T>* out) {
  const bool big = header_.encoding == PlyEncoding::kBinaryBigEndian;
  const std::size_t k = props.size();
  // Each row has at least one byte per property.
  std::uint64_t cap = (bytes_.size() - pos_) / std::max<std::size_t>(1, e.properties.size());
  out->clear();
  out->reserve(static_cast<std::size_t>(std::min(e.count, cap)) * k);
  std::vector<int> slot(e.properties.size(), -1);
  for (std::size_t j = 0; j < k; ++j) slot[static_cast<std::size_t>(props[j])] = static_cast<int>(j);
  std::vector<T> row_values(k);
  for (std::uint64_t row = 0; row < e.count; ++row) {
    for (std::size_t q = 0; q < e.properties.size(); ++q) {
      const PlyProperty& p = e.properties[q];
      if (p.is_list) {
        absl::Status s = SkipListItems(e, p, row);
        if (!s.ok()) return s;
        continue;
      }
      std::size_t sz = PlyTypeSize(p.type);
      if (bytes_.size() - pos_ < sz) return Truncated(e, row);
      if (slot[q] >= 0) row_values[static_cast<std::size_t>(slot[q])] = LoadAs<T>(bytes_.data() + pos_, p.type, big);
      pos_ += sz;
    }
    out->insert(out->end(), row_values.begin(), row_values.end());
  }
  return absl::OkStatus();
}

template <typename T>
absl::Status PlyBodyReader::ReadAscii(const PlyElement& e, const std::vector<int>& props,
                                      std::vector<T>* out) {
  const std::size_t k = props.size();
  // Each row has at least two characters per property (a digit and a separator).
  std::uint64_t cap = (bytes_.size() - pos_) / (2 * std::max<std::size_t>(1, e.properties.size())) + 1;
  out->clear();
  out->reserve(static_cast<std::size_t>(std::min(e.count, cap)) * k);
  std::vector<int> slot(e.properties.size(), -1);
  for (std::size_t j = 0; j < k; ++j) slot[static_cast<std::size_t>(props[j])] = static_cast<int>(j);
  std::vector<T> row_values(k);
  std::string_view tok;
  for (std::uint64_t row = 0; row < e.count; ++row) {
    if (!BeginRow()) return Truncated(e, row);
    for (std::size_t q = 0; q < e.properties.size(); ++q) {
      const PlyProperty& p = e.properties[q];
      if (p.is_list) {
        absl::Status s = SkipListItems(e, p, row);
        if (!s.ok()) return s;
        continue;
      }
      if (!NextToken(&tok)) return Truncated(e, row);
      if (slot[q] < 0) continue;
      T v{};
      bool ok;
      if constexpr (sizeof(T) == 4) {
        if (p.type == PlyType::kFloat32) {
          ok = ParseFloat(tok, &v);
        } else {
          double d;
          ok = ParseDouble(tok, &d);
          v = NarrowToFloat(d);
        }
      } else {
        ok = ParseDouble(tok, &v);
      }
      if (!ok) return RowError(e, row, Cat("property ", p.name, ": not a number: ", Quote(tok)));
      row_values[static_cast<std::size_t>(slot[q])] = v;
    }
    if (absl::Status s = EndRow(e, row); !s.ok()) return s;
    out->insert(out->end(), row_values.begin(), row_values.end());
  }
  return absl::OkStatus();
}

template <typename T>
absl::Status PlyBodyReader::ReadImpl(int element, const std::vector<int>& props,
                                     std::vector<T>* out) {
  absl::Status s = SkipTo(element);
  if (!s.ok()) return s;
  const PlyElement& e = header_.elements[static_cast<std::size_t>(element)];
  for (int q : props) {
    if (e.properties[static_cast<std::size_t>(q)].is_list) {
      return Invalid(name_, "property ", e.properties[static_cast<std::size_t>(q)].name, " of ",
                     e.name, " is a list, expected a scalar");
    }
  }
  ++next_element_;
  if (header_.encoding == PlyEncoding::kAscii) return ReadAscii(e, props, out);
  if (e.has_list) return ReadBinaryVariable(e, props, out);
  return ReadBinaryFixed(e, props, out);
}

absl::Status PlyBodyReader::Read(int element, const std::vector<int>& props, std::vector<float>* out) {
  return ReadImpl(element, props, out);
}
absl::Status PlyBodyReader::Read(int element, const std::vector<int>& props, std::vector<double>* out) {
  return ReadImpl(element, props, out);
}

absl::StatusOr<PointCloud> ParsePly(std::string_view bytes, std::string_view name,
                                    CloudFileInfo* info, std::uint64_t max_points) {
  absl::StatusOr<PlyHeader> header = ParsePlyHeader(bytes, name);
  if (!header.ok()) return header.status();
  int v = header->Find("vertex");
  if (v < 0) return Invalid(name, "PLY header has no vertex element");
  const PlyElement& e = header->elements[static_cast<std::size_t>(v)];
  std::vector<int> props;
  for (std::string_view axis : {"x", "y", "z"}) {
    int q = e.Find(axis);
    if (q < 0) return Invalid(name, "PLY vertex element has no property ", axis);
    props.push_back(q);
  }
  if (info) {
    info->format = CloudFormat::kPly;
    info->variant = std::string(PlyEncodingName(header->encoding));
  }
  if (absl::Status s = CheckPointLimit(name, e.count, max_points); !s.ok()) return s;
  PointCloud cloud;
  PlyBodyReader reader(bytes, *header, name);
  // Float32 binary coordinates are read as they are (one memcpy when they
  // are the whole row) and re-centred only when far from 0; everything else
  // (double, integer, ascii text) is read in double precision and made
  // relative to the origin before it becomes float.
  bool float_binary = header->encoding != PlyEncoding::kAscii;
  for (int q : props) {
    float_binary = float_binary && e.properties[static_cast<std::size_t>(q)].type == PlyType::kFloat32;
  }
  if (float_binary) {
    if (absl::Status s = reader.Read(v, props, &cloud.xyz); !s.ok()) return s;
    cloud.origin = LocalizeFloats(cloud.xyz.data(), cloud.size());
    return cloud;
  }
  std::vector<double> xyz;
  if (absl::Status s = reader.Read(v, props, &xyz); !s.ok()) return s;
  ReserveFloats(&cloud.xyz, xyz.size());
  cloud.xyz.resize(xyz.size());
  cloud.origin = LocalizeDoubles(xyz.data(), xyz.size() / 3, cloud.xyz.data());
  return cloud;
}

absl::StatusOr<std::string> SerializePly(PointCloudView cloud, CloudEncoding encoding) {
  std::string_view enc;
  switch (encoding) {
    case CloudEncoding::kBinary: enc = "binary_little_endian"; break;
    case CloudEncoding::kBinaryBigEndian: enc = "binary_big_endian"; break;
    case CloudEncoding::kAscii: enc = "ascii"; break;
    case CloudEncoding::kBinaryCompressed:
      return absl::InvalidArgumentError("PLY has no compressed encoding");
  }
  std::string out = Cat("ply\nformat ", enc,
                                 " 1.0\ncomment written by ogskel\nelement vertex ", cloud.size,
                                 "\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  const std::size_t n = cloud.size;
  if (encoding == CloudEncoding::kAscii) {
    out.reserve(out.size() + n * 30);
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
  std::size_t head = out.size();
  out.resize(head + n * 12);
  if (n == 0) return out;
  char* dst = out.data() + head;
  if (encoding == CloudEncoding::kBinary) {
    std::memcpy(dst, cloud.xyz, n * 12);
  } else {
    for (std::size_t i = 0; i < 3 * n; ++i) Store<float>(dst + 4 * i, cloud.xyz[i], true);
  }
  return out;
}

}  // namespace ogskel::io::internal
