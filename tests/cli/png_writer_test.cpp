#include "png_writer.h"

#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "gtest/gtest.h"

namespace ogskel::cli {
namespace {

std::uint32_t U32(const std::string& s, std::size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

struct Chunk {
  std::string type, data;
};

// Splits a PNG into chunks, checking every CRC.
std::vector<Chunk> Chunks(const std::string& png) {
  std::vector<Chunk> chunks;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t len = U32(png, at);
    EXPECT_LE(at + 12 + len, png.size());
    if (at + 12 + len > png.size()) break;
    Chunk c{png.substr(at + 4, 4), png.substr(at + 8, len)};
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(png.data() + at + 4), len + 4);
    EXPECT_EQ(U32(png, at + 8 + len), static_cast<std::uint32_t>(crc)) << c.type;
    chunks.push_back(c);
    at += 12 + len;
  }
  EXPECT_EQ(at, png.size());
  return chunks;
}

TEST(PngWriter, ChunksCrcsAndPixelsDecode) {
  Image img(7, 5, 255, 255, 255);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      img.at(x, y)[0] = std::uint8_t(x * 30);
      img.at(x, y)[1] = std::uint8_t(y * 50);
      img.at(x, y)[2] = std::uint8_t(x * y);
    }
  const std::string png = EncodePng(img);
  const std::vector<Chunk> chunks = Chunks(png);
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(chunks[0].type, "IHDR");
  ASSERT_EQ(chunks[0].data.size(), 13u);
  EXPECT_EQ(U32(chunks[0].data, 0), 7u);
  EXPECT_EQ(U32(chunks[0].data, 4), 5u);
  EXPECT_EQ(chunks[0].data[8], 8);  // bit depth
  EXPECT_EQ(chunks[0].data[9], 2);  // RGB
  EXPECT_EQ(chunks[1].type, "IDAT");
  EXPECT_EQ(chunks[2].type, "IEND");
  EXPECT_TRUE(chunks[2].data.empty());

  const std::size_t expected = 5 * (1 + 3 * 7);
  std::string raw(expected + 16, '\0');
  uLongf raw_size = raw.size();
  ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_size,
                       reinterpret_cast<const Bytef*>(chunks[1].data.data()), chunks[1].data.size()),
            Z_OK);
  ASSERT_EQ(raw_size, expected);
  for (int y = 0; y < 5; ++y) {
    EXPECT_EQ(raw[y * 22], 0);  // filter None
    for (int x = 0; x < 7; ++x)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::uint8_t(raw[y * 22 + 1 + 3 * x + k]), img.at(x, y)[k]);
  }
}

TEST(PngWriter, WritesFileAndNamesItOnError) {
  const std::string path = ::testing::TempDir() + "/png_writer_test.png";
  Image img(3, 3, 10, 20, 30);
  ASSERT_TRUE(WritePng(path, img).ok());
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), EncodePng(img));
  std::remove(path.c_str());
  const absl::Status bad = WritePng("/nonexistent-dir/x.png", img);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("/nonexistent-dir/x.png"), std::string::npos);
}

}  // namespace
}  // namespace ogskel::cli
