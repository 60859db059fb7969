// Internal helpers shared by the format readers and writers (not installed).
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"

namespace ogskel::io::internal {

// Debian's Abseil has its own absl::string_view (not std::string_view), so
// std::string_view arguments are converted before they reach absl::StrCat.
template <typename T>
inline decltype(auto) ToAlphaNum(const T& v) {
  if constexpr (std::is_same_v<T, std::string_view>) {
    return absl::string_view(v.data(), v.size());
  } else {
    return (v);
  }
}
template <typename... Args>
std::string Cat(const Args&... args) {
  return absl::StrCat(ToAlphaNum(args)...);
}

// Errors always start with the file's name.
template <typename... Args>
absl::Status Invalid(std::string_view name, const Args&... args) {
  return absl::InvalidArgumentError(Cat(name, ": ", args...));
}
template <typename... Args>
absl::Status Unsupported(std::string_view name, const Args&... args) {
  return absl::UnimplementedError(Cat(name, ": ", args...));
}

// Overflow-checked arithmetic: false on overflow.
inline bool MulU64(std::uint64_t a, std::uint64_t b, std::uint64_t* out) {
  return !__builtin_mul_overflow(a, b, out);
}
inline bool AddU64(std::uint64_t a, std::uint64_t b, std::uint64_t* out) {
  return !__builtin_add_overflow(a, b, out);
}

// double -> float without undefined behaviour: out-of-range values become
// +-inf (as IEEE rounding would give), NaN stays NaN.
inline float NarrowToFloat(double d) {
  constexpr double kMax = 3.4028234663852886e38;  // FLT_MAX
  if (d > kMax) return __builtin_inff();
  if (d < -kMax) return -__builtin_inff();
  return static_cast<float>(d);
}

// Whole-file I/O. NotFound (with the path) when the file does not exist.
absl::StatusOr<std::string> ReadFileBytes(const std::string& path);

// A whole file in memory: a read-only private mapping of a regular file
// (populated up front up to 256 MiB: no copy and no page-by-page faults), or its bytes read
// into a string when the file cannot be mapped (pipes, empty files).
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(FileBytes&& other) noexcept { *this = std::move(other); }
  FileBytes& operator=(FileBytes&& other) noexcept;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes();

  std::string_view bytes() const { return map_ ? std::string_view(map_, map_size_) : std::string_view(data_); }

  static absl::StatusOr<FileBytes> Open(const std::string& path);

 private:
  const char* map_ = nullptr;
  std::size_t map_size_ = 0;
  std::string data_;
};

// Reserves room for n floats; for large buffers asks the kernel for huge
// pages first, which makes first touch of a 12 MB cloud ~6x cheaper.
void ReserveFloats(std::vector<float>* v, std::size_t n);
absl::Status WriteFileBytes(const std::string& path, std::string_view bytes);

// Lower-case extension without the dot ("" when none).
std::string Extension(std::string_view path);

inline bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Pops the next line from `rest` (without '\n' and a trailing '\r').
std::string_view NextLine(std::string_view& rest);
std::string_view StripSpace(std::string_view s);
// Splits on runs of whitespace.
std::vector<std::string_view> SplitWords(std::string_view line);

// Strict number parsing of a whole token (a leading '+' is allowed for floats).
bool ParseU64(std::string_view s, std::uint64_t* v);
bool ParseI64(std::string_view s, std::int64_t* v);
bool ParseFloat(std::string_view s, float* v);
bool ParseDouble(std::string_view s, double* v);

// Shortest text that reads back to the same value ("nan", "inf", "-inf" for
// non-finite values).
void AppendFloat(std::string* out, float v);
void AppendDouble(std::string* out, double v);
void AppendInt(std::string* out, std::int64_t v);

// Quotes a token for an error message, cut to a readable length.
std::string Quote(std::string_view token);

// Little/big-endian loads and stores of trivially copyable values.
template <typename T>
inline T Load(const char* p, bool big_endian) {
  static_assert(sizeof(T) <= 8);
  if (!big_endian) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
  }
  char tmp[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) tmp[i] = p[sizeof(T) - 1 - i];
  T v;
  std::memcpy(&v, tmp, sizeof(T));
  return v;
}
template <typename T>
inline T LoadLE(const char* p) {
  return Load<T>(p, false);
}
template <typename T>
inline void Store(char* p, T v, bool big_endian) {
  std::memcpy(p, &v, sizeof(T));
  if (big_endian) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(p[i], p[sizeof(T) - 1 - i]);
  }
}
template <typename T>
inline void AppendLE(std::string* out, T v) {
  char tmp[sizeof(T)];
  std::memcpy(tmp, &v, sizeof(T));
  out->append(tmp, sizeof(T));
}

static_assert(std::endian::native == std::endian::little,
              "ogskel_formats assumes a little-endian host");

}  // namespace ogskel::io::internal
