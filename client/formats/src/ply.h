// Internal: the PLY header and a body reader shared by the point-cloud and
// skeleton readers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ogskel::io::internal {

enum class PlyType : std::uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };
enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

std::size_t PlyTypeSize(PlyType type);
std::string_view PlyEncodingName(PlyEncoding encoding);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the item type for lists
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // lists only
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  bool has_list = false;
  std::uint64_t row_size = 0;  // bytes of one binary row when !has_list

  // Index of the property called `name`, or -1.
  int Find(std::string_view prop_name) const;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  // first byte after the end_header line

  // Index of the element called `name`, or -1.
  int Find(std::string_view element_name) const;
};

// True when `bytes` starts with the PLY magic line.
bool HasPlyMagic(std::string_view bytes);

absl::StatusOr<PlyHeader> ParsePlyHeader(std::string_view bytes, std::string_view name);

// Walks the body element by element, in file order.
class PlyBodyReader {
 public:
  PlyBodyReader(std::string_view bytes, const PlyHeader& header, std::string_view name);

  // Skips whole elements until `element` (an index into header.elements) is next.
  absl::Status SkipTo(int element);
  // Reads the scalar properties `props` (indices into the element's properties)
  // of the next element, row-major into `out` (count * props.size() values).
  absl::Status Read(int element, const std::vector<int>& props, std::vector<float>* out);
  absl::Status Read(int element, const std::vector<int>& props, std::vector<double>* out);

 private:
  template <typename T>
  absl::Status ReadImpl(int element, const std::vector<int>& props, std::vector<T>* out);
  absl::Status Skip(const PlyElement& e);
  template <typename T>
  absl::Status ReadBinaryFixed(const PlyElement& e, const std::vector<int>& props, std::vector<T>* out);
  template <typename T>
  absl::Status ReadBinaryVariable(const PlyElement& e, const std::vector<int>& props,
                                  std::vector<T>* out);
  template <typename T>
  absl::Status ReadAscii(const PlyElement& e, const std::vector<int>& props, std::vector<T>* out);
  // Ascii rows are lines: NextToken never passes the end of the line, and
  // a row with a missing or an extra value is an error naming its line.
  bool NextToken(std::string_view* token);
  // BeginRow skips blank lines; false at the end of the data.
  bool BeginRow();
  // EndRow expects the end of the row's line (extra values are an error).
  absl::Status EndRow(const PlyElement& e, std::uint64_t row);
  absl::Status SkipListItems(const PlyElement& e, const PlyProperty& p, std::uint64_t row);
  absl::Status Truncated(const PlyElement& e, std::uint64_t row) const;
  // Ascii: "NAME: line L (vertex R): WHAT".
  absl::Status RowError(const PlyElement& e, std::uint64_t row, std::string_view what) const;

  std::string_view bytes_;
  const PlyHeader& header_;
  std::string_view name_;
  std::size_t pos_;
  std::uint64_t line_ = 1;  // ascii: the line pos_ is on (1 = the magic line)
  int next_element_ = 0;
};

}  // namespace ogskel::io::internal
