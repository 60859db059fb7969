// lzf_fuzzer: the LZF decoder behind PCD binary_compressed. The first four
// bytes give the expected output size (its low 16 bits), the rest is the stream.
// The same bytes also go through LzfCompress, whose output must decode back
// to exactly them.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.h"
#include "ogskel/formats/lzf.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);

  if (size >= 4) {
    // 16 bits of the little-endian size: larger outputs take no other path
    // through the decoder, only more time per run; bytes 2 and 3 are ignored.
    const std::size_t output_size = std::size_t{data[0]} | std::size_t{data[1]} << 8;
    absl::StatusOr<std::string> out = ogskel::io::LzfDecompress(bytes.substr(4), output_size);
    OGSKEL_FUZZ_CHECK(!out.ok() || out->size() == output_size);
  }

  const std::string packed = ogskel::io::LzfCompress(bytes);
  OGSKEL_FUZZ_CHECK(packed.size() <= size + size / 32 + 1);
  absl::StatusOr<std::string> unpacked = ogskel::io::LzfDecompress(packed, size);
  OGSKEL_FUZZ_CHECK(unpacked.ok());
  OGSKEL_FUZZ_CHECK(*unpacked == bytes);
  return 0;
}
