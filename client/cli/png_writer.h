// png_writer.h: 8-bit RGB PNG encoding (zlib deflate + CRC-32), no libpng.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace ogskel::cli {

// An RGB image, row-major, 3 bytes per pixel, top row first.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  Image() = default;
  Image(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b);
  std::uint8_t* at(int x, int y) { return rgb.data() + 3 * (std::size_t(y) * width + x); }
  const std::uint8_t* at(int x, int y) const { return rgb.data() + 3 * (std::size_t(y) * width + x); }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

// EncodePng returns the bytes of a PNG file (signature, IHDR, IDAT, IEND; every
// row with filter type 0). Requires rgb.size() == 3 * width * height.
std::string EncodePng(const Image& image);

// WritePng writes EncodePng(image) to `path` atomically (io::WriteFileAtomically);
// errors name the file.
absl::Status WritePng(const std::string& path, const Image& image);

}  // namespace ogskel::cli
