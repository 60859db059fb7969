// LZF through liblzf (Marc Lehmann's, from Debian's liblzf-dev, compiled in
// from its sources: see CMakeLists.txt), with the checks PCD needs around it:
// an exact output size, and errors instead of zeros and errno.
#include "ogskel/formats/lzf.h"

#include <lzf.h>

#include <algorithm>
#include <cerrno>
#include <limits>

#include "common.h"

namespace ogskel::io {
namespace {

// LZF's stored form: literal runs of at most 32 bytes, each after a control
// byte (run length - 1). For inputs liblzf's unsigned int lengths cannot
// hold; any LZF decoder reads it.
std::string Literals(std::string_view input) {
  std::string out;
  out.reserve(input.size() + input.size() / 32 + 1);
  for (std::size_t i = 0; i < input.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, input.size() - i);
    out += static_cast<char>(n - 1);
    out.append(input.substr(i, n));
  }
  return out;
}

constexpr std::size_t kMaxLength = std::numeric_limits<unsigned int>::max();

}  // namespace

std::string LzfCompress(std::string_view input) {
  if (input.empty()) return {};
  if (input.size() > kMaxLength) return Literals(input);
  // Incompressible input costs one control byte per 32 literal bytes.
  std::string out(input.size() + input.size() / 32 + 1, '\0');
  const unsigned int n = lzf_compress(input.data(), static_cast<unsigned int>(input.size()),
                                      out.data(), static_cast<unsigned int>(out.size()));
  if (n == 0) return Literals(input);
  out.resize(n);
  return out;
}

absl::StatusOr<std::string> LzfDecompress(std::string_view input, std::size_t output_size) {
  if (input.empty()) {
    if (output_size == 0) return std::string();
    return absl::InvalidArgumentError(
        internal::Cat("LZF stream is empty, expected ", output_size, " bytes"));
  }
  if (input.size() > kMaxLength || output_size > kMaxLength) {
    return absl::InvalidArgumentError("LZF stream or output larger than 4 GiB");
  }
  // One byte of room beyond the expected size tells "too long" from "exact".
  std::string out(output_size + 1, '\0');
  errno = 0;
  const unsigned int n = lzf_decompress(input.data(), static_cast<unsigned int>(input.size()),
                                        out.data(), static_cast<unsigned int>(out.size()));
  if (n == 0 && errno == E2BIG) {
    return absl::InvalidArgumentError(
        internal::Cat("LZF stream expands to more than the expected ", output_size, " bytes"));
  }
  if (n == 0) {
    return absl::InvalidArgumentError(
        "LZF stream is corrupt or truncated (a back reference before the start of the output, "
        "or a run beyond the end of the stream)");
  }
  if (n > output_size) {
    return absl::InvalidArgumentError(
        internal::Cat("LZF stream expands to more than the expected ", output_size, " bytes"));
  }
  if (n < output_size) {
    return absl::InvalidArgumentError(
        internal::Cat("LZF stream expands to ", n, " bytes, expected ", output_size));
  }
  out.resize(n);
  return out;
}

}  // namespace ogskel::io
