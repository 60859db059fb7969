// LZF, the format of liblzf (Marc Lehmann), written from its description:
//   control byte c < 32:  a literal run of c + 1 bytes follows;
//   otherwise:            len = c >> 5 (7 means: add the next byte),
//                         offset = ((c & 31) << 8 | next byte) + 1,
//                         copy len + 2 bytes from `offset` bytes back.
#include "ogskel/formats/lzf.h"

#include <cstdint>
#include <cstring>
#include <vector>

#include "absl/strings/str_cat.h"

namespace ogskel::io {
namespace {

constexpr std::size_t kMaxLiteral = 32;
constexpr std::size_t kMaxOffset = 1 << 13;  // 8192
constexpr std::size_t kMaxMatch = 7 + 255 + 2;  // 264
constexpr int kHashBits = 14;

void FlushLiterals(std::string* out, const char* data, std::size_t begin, std::size_t end) {
  while (begin < end) {
    std::size_t n = end - begin < kMaxLiteral ? end - begin : kMaxLiteral;
    out->push_back(static_cast<char>(n - 1));
    out->append(data + begin, n);
    begin += n;
  }
}

inline std::uint32_t Hash3(const unsigned char* p) {
  std::uint32_t v = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  return (v * 2654435761u) >> (32 - kHashBits);
}

}  // namespace

std::string LzfCompress(std::string_view input) {
  const auto* in = reinterpret_cast<const unsigned char*>(input.data());
  const std::size_t n = input.size();
  std::string out;
  out.reserve(n + n / 32 + 1);
  std::vector<std::int64_t> table(std::size_t{1} << kHashBits, -1);
  std::size_t lit = 0;
  std::size_t ip = 0;
  while (ip + 2 < n) {
    std::uint32_t h = Hash3(in + ip);
    std::int64_t ref = table[h];
    table[h] = static_cast<std::int64_t>(ip);
    if (ref >= 0 && ip - static_cast<std::size_t>(ref) <= kMaxOffset &&
        std::memcmp(in + ref, in + ip, 3) == 0) {
      std::size_t r = static_cast<std::size_t>(ref);
      std::size_t max_len = n - ip < kMaxMatch ? n - ip : kMaxMatch;
      std::size_t len = 3;
      while (len < max_len && in[r + len] == in[ip + len]) ++len;
      FlushLiterals(&out, input.data(), lit, ip);
      std::size_t off = ip - r - 1;
      std::size_t l = len - 2;
      if (l < 7) {
        out.push_back(static_cast<char>((l << 5) | (off >> 8)));
      } else {
        out.push_back(static_cast<char>((7 << 5) | (off >> 8)));
        out.push_back(static_cast<char>(l - 7));
      }
      out.push_back(static_cast<char>(off & 0xff));
      // Index the positions inside the match, so later repeats find them.
      for (std::size_t k = ip + 1; k < ip + len && k + 2 < n; ++k) {
        table[Hash3(in + k)] = static_cast<std::int64_t>(k);
      }
      ip += len;
      lit = ip;
    } else {
      ++ip;
    }
  }
  FlushLiterals(&out, input.data(), lit, n);
  return out;
}

absl::StatusOr<std::string> LzfDecompress(std::string_view input, std::size_t output_size) {
  std::string out(output_size, '\0');
  const auto* ip = reinterpret_cast<const unsigned char*>(input.data());
  const auto* in_end = ip + input.size();
  char* op = out.data();
  char* const out_begin = op;
  char* const out_end = op + output_size;
  while (ip < in_end) {
    std::size_t ctrl = *ip++;
    if (ctrl < 32) {
      std::size_t len = ctrl + 1;
      if (static_cast<std::size_t>(in_end - ip) < len) {
        return absl::InvalidArgumentError(absl::StrCat(
            "LZF stream truncated: literal run of ", len, " bytes at input offset ",
            (ip - 1) - reinterpret_cast<const unsigned char*>(input.data()), " has only ",
            in_end - ip, " bytes left"));
      }
      if (static_cast<std::size_t>(out_end - op) < len) {
        return absl::InvalidArgumentError(
            absl::StrCat("LZF data expands to more than the announced ", output_size, " bytes"));
      }
      std::memcpy(op, ip, len);
      op += len;
      ip += len;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_end) return absl::InvalidArgumentError("LZF stream truncated in a back reference");
        len += *ip++;
      }
      if (ip >= in_end) return absl::InvalidArgumentError("LZF stream truncated in a back reference");
      std::size_t off = ((ctrl & 0x1f) << 8) + *ip++ + 1;
      len += 2;
      if (static_cast<std::size_t>(op - out_begin) < off) {
        return absl::InvalidArgumentError(absl::StrCat(
            "LZF back reference ", off, " bytes back at output offset ", op - out_begin,
            " points before the start of the data"));
      }
      if (static_cast<std::size_t>(out_end - op) < len) {
        return absl::InvalidArgumentError(
            absl::StrCat("LZF data expands to more than the announced ", output_size, " bytes"));
      }
      const char* ref = op - off;
      if (off >= len) {
        std::memcpy(op, ref, len);
        op += len;
      } else {
        for (std::size_t i = 0; i < len; ++i) *op++ = *ref++;  // overlapping run
      }
    }
  }
  if (op != out_end) {
    return absl::InvalidArgumentError(absl::StrCat("LZF data expands to ", op - out_begin,
                                                   " bytes, expected ", output_size));
  }
  return out;
}

}  // namespace ogskel::io
