// ogskel/formats/lzf.h: LZF compression (liblzf), as used by PCD binary_compressed.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace ogskel::io {

// LzfCompress returns the LZF stream of `input` (liblzf's lzf_compress:
// literal runs of 1..32 bytes and back references of 3..264 bytes up to
// 8 KiB back). Never fails; the output is at most input.size() +
// input.size() / 32 + 1 bytes.
std::string LzfCompress(std::string_view input);

// LzfDecompress decodes an LZF stream (liblzf's lzf_decompress, which checks
// every run against both buffers) that must expand to exactly `output_size`
// bytes. InvalidArgument (without a file name; callers prefix it) for a
// corrupt or truncated stream or output that would exceed or fall short of
// `output_size`. Never reads or writes out of bounds.
absl::StatusOr<std::string> LzfDecompress(std::string_view input, std::size_t output_size);

}  // namespace ogskel::io
