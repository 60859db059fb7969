#include <cmath>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/lzf.h"
#include "ogskel/formats/point_cloud_io.h"
#include "test_util.h"

namespace ogskel::io {
namespace {

using ::testing::HasSubstr;
using testing::Msg;
using testing::Put;
using testing::RandomCloud;

constexpr auto kInvalid = absl::StatusCode::kInvalidArgument;
constexpr auto kUnimplemented = absl::StatusCode::kUnimplemented;

// ---- XYZ -------------------------------------------------------------------

TEST(formats_XyzRoundTrip, ShortestTextIsExact) {
  PointCloud c = RandomCloud(2000, 11, 1000.0f);
  auto text = SerializePointCloud(c.view(), CloudFormat::kXyz);
  ASSERT_TRUE(text.ok());
  CloudFileInfo info;
  auto back = ParsePointCloud(*text, CloudFormat::kAuto, "c.xyz", &info);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(info.format, CloudFormat::kXyz);
  EXPECT_EQ(back->xyz, c.xyz);
  EXPECT_FALSE(SerializePointCloud(c.view(), CloudFormat::kXyz, CloudEncoding::kBinaryCompressed).ok());
}

TEST(formats_XyzRead, Variants) {
  const std::vector<float> want = {1, 2, 3, -4.5f, 5e-3f, 6e3f};
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"spaces", "1 2 3\n-4.5 0.005 6000\n"},
      {"tabs and crlf", "1\t2\t3\r\n-4.5\t5e-3\t6e3\r\n"},
      {"commas", "1,2,3\n-4.5,0.005,6000\n"},
      {"comma and space", "1, 2, 3\n-4.5, 0.005, 6000"},
      {"header", "x y z\n1 2 3\n-4.5 0.005 6000\n"},
      {"csv header extra columns", "X,Y,Z,intensity,r,g,b\n1,2,3,100,1,2,3\n-4.5,0.005,6000,7,8,9,0\n"},
      {"reordered named columns", "id;z;y;x\n0;3;2;1\n1;6000;0.005;-4.5\n"},
      {"cloudcompare header", "//X Y Z R G B\n1 2 3 255 0 0\n-4.5 0.005 6000 0 255 0\n"},
      {"comments and blank lines", "# scan 1\n\n1 2 3 # first\n   \n# more\n-4.5 0.005 6000\n\n"},
      {"plus signs and extra", "+1 +2 +3 9 9\n-4.5 5E-3 6E+3 9 9\n"},
  };
  for (const auto& [what, text] : cases) {
    auto c = ParsePointCloud(text, CloudFormat::kXyz, "v.xyz");
    ASSERT_TRUE(c.ok()) << what << ": " << c.status();
    EXPECT_EQ(c->xyz, want) << what;
  }
}

TEST(formats_XyzRead, EmptyAndCommentOnlyFilesGiveNoPoints) {
  for (const char* text : {"", "\n\n", "# nothing\n", "x y z\n"}) {
    auto c = ParsePointCloud(text, CloudFormat::kXyz, "e.xyz");
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->size(), 0u);
  }
}

TEST(formats_XyzMalformed, Variants) {
  EXPECT_ERROR(ParsePointCloud("1 2 3\n4 5\n", CloudFormat::kXyz, "bad.xyz"), kInvalid,
               "bad.xyz: line 2: expected at least 3 columns (x y z), found 2");
  EXPECT_ERROR(ParsePointCloud("1 2 3\n4 five 6\n", CloudFormat::kXyz, "bad.xyz"), kInvalid,
               "bad.xyz: line 2: y is not a number: \"five\"");
  EXPECT_ERROR(ParsePointCloud("x y z\nx y z\n", CloudFormat::kXyz, "bad.xyz"), kInvalid,
               "bad.xyz: line 2: x is not a number");
  EXPECT_ERROR(ParsePointCloud("1 2 3-\n", CloudFormat::kXyz, "bad.xyz"), kInvalid, "bad.xyz: line 1: z");
  EXPECT_ERROR(ParsePointCloud("1 2 +-3\n", CloudFormat::kXyz, "bad.xyz"), kInvalid, "bad.xyz: line 1: z");
}

TEST(formats_XyzRead, OverflowBecomesInfinityLikeStrtod) {
  auto c = ParsePointCloud("1e39 -1e39 1e-50\n", CloudFormat::kXyz, "o.xyz");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE(std::isinf(c->xyz[0]));
  EXPECT_TRUE(std::isinf(c->xyz[1]));
  EXPECT_EQ(c->xyz[2], 0.0f);
}

// ---- LZF -------------------------------------------------------------------

TEST(formats_Lzf, RoundTripOfVariousInputs) {
  std::mt19937 rng(5);
  std::vector<std::string> inputs = {"", "a", "ab", "abc", "aaaa", std::string(10000, 'z'),
                                     "abcabcabcabcabcabcabcabcabcabc"};
  std::string random(50000, '\0');
  for (char& ch : random) ch = static_cast<char>(rng() & 0xff);
  inputs.push_back(random);
  std::string repetitive;
  for (int i = 0; i < 20000; ++i) repetitive += static_cast<char>('a' + (rng() % 4));
  inputs.push_back(repetitive);
  PointCloud c = RandomCloud(5000, 3);
  inputs.emplace_back(reinterpret_cast<const char*>(c.xyz.data()), c.xyz.size() * 4);
  for (const std::string& in : inputs) {
    std::string packed = LzfCompress(in);
    EXPECT_LE(packed.size(), in.size() + in.size() / 32 + 1);
    auto out = LzfDecompress(packed, in.size());
    ASSERT_TRUE(out.ok()) << out.status();
    EXPECT_EQ(*out, in);
  }
  EXPECT_LT(LzfCompress(std::string(10000, 'z')).size(), 200u);
}

TEST(formats_Lzf, HandMadeStreamWithLiteralsAndBackReferences) {
  // Literal "abc" (ctrl 2), then a short back reference: len code 1 -> 3
  // bytes, offset 3 ("abc" again), then a long back reference: code 7 + 3 ->
  // 12 bytes, offset 1 (run of 'c'), then literal "Z".
  std::string stream = std::string("\x02" "abc", 4) + std::string("\x20\x02", 2) +
                       std::string("\xE0\x03\x00", 3) + std::string("\x00Z", 2);
  auto out = LzfDecompress(stream, 3 + 3 + 12 + 1);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(*out, "abcabc" + std::string(12, 'c') + "Z");
}

TEST(formats_Lzf, MalformedStreams) {
  EXPECT_THAT(Msg(LzfDecompress(std::string("\x05" "ab", 3), 6).status()), HasSubstr("truncated"));
  EXPECT_THAT(Msg(LzfDecompress(std::string("\x00" "a\x20\x05", 4), 4).status()),
              HasSubstr("before the start"));
  EXPECT_THAT(Msg(LzfDecompress(std::string("\x02" "abc", 4), 2).status()), HasSubstr("more than"));
  EXPECT_THAT(Msg(LzfDecompress(std::string("\x02" "abc", 4), 5).status()), HasSubstr("expected 5"));
  EXPECT_THAT(Msg(LzfDecompress(std::string("\x00" "a\xE0", 3), 10).status()), HasSubstr("truncated"));
  EXPECT_THAT(Msg(LzfDecompress(std::string("\x00" "a\x20", 3), 10).status()), HasSubstr("truncated"));
}

// ---- PCD -------------------------------------------------------------------

TEST(formats_PcdRoundTrip, AllEncodings) {
  PointCloud c = RandomCloud(3000, 21);
  for (CloudEncoding enc : {CloudEncoding::kAscii, CloudEncoding::kBinary, CloudEncoding::kBinaryCompressed}) {
    auto bytes = SerializePointCloud(c.view(), CloudFormat::kPcd, enc);
    ASSERT_TRUE(bytes.ok());
    CloudFileInfo info;
    auto back = ParsePointCloud(*bytes, CloudFormat::kAuto, "c.pcd", &info);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(info.format, CloudFormat::kPcd);
    EXPECT_EQ(back->xyz, c.xyz) << info.variant;
  }
  EXPECT_FALSE(SerializePointCloud(c.view(), CloudFormat::kPcd, CloudEncoding::kBinaryBigEndian).ok());
}

TEST(formats_PcdRoundTrip, ThroughFileAndContentSniffing) {
  PointCloud c = RandomCloud(100, 4);
  std::string path = testing::TempPath("cloud.pcd");
  ASSERT_TRUE(WritePointCloud(path, c.view(), CloudFormat::kAuto, CloudEncoding::kBinaryCompressed).ok());
  CloudFileInfo info;
  auto back = ReadPointCloud(path, CloudFormat::kAuto, &info);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->xyz, c.xyz);
  EXPECT_EQ(info.variant, "binary_compressed");
  // Content wins over a misleading name.
  auto bytes = *SerializePointCloud(c.view(), CloudFormat::kPcd);
  back = ParsePointCloud(bytes, CloudFormat::kAuto, "cloud.txt", &info);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(info.format, CloudFormat::kPcd);
}

std::string PclHeader(const std::string& fields, const std::string& size, const std::string& type,
                      const std::string& count, int n, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size +
         "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(n) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data + "\n";
}

TEST(formats_PcdRead, AsciiWithRgbAndNormals) {
  std::string text = PclHeader("x y z rgb normal_x normal_y normal_z curvature", "4 4 4 4 4 4 4 4",
                               "F F F F F F F F", "1 1 1 1 1 1 1 1", 2, "ascii") +
                     "1 2 3 4.808e+06 0 0 1 0.1\n4 5 6 nan 0 1 0 0.2\n";
  auto c = ParsePointCloud(text, CloudFormat::kPcd, "a.pcd");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->xyz, (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(formats_PcdRead, BinaryWithPaddingCountsAndMixedTypes) {
  // rgb (U4) first, x as F8, a 3-float "_" padding field, y as I2, z as F4.
  std::string bytes = PclHeader("rgb x _ y z", "4 8 4 2 4", "U F F I F", "1 1 3 1 1", 2, "binary");
  for (int i = 0; i < 2; ++i) {
    Put<std::uint32_t>(&bytes, 0xff00ffu);
    Put<double>(&bytes, 1.25 + i);
    for (int k = 0; k < 3; ++k) Put<float>(&bytes, 99);
    Put<std::int16_t>(&bytes, static_cast<std::int16_t>(-2 - i));
    Put<float>(&bytes, 3.5f + static_cast<float>(i));
  }
  auto c = ParsePointCloud(bytes, CloudFormat::kAuto, "b.bin");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->xyz, (std::vector<float>{1.25f, -2, 3.5f, 2.25f, -3, 4.5f}));
}

TEST(formats_PcdRead, BinaryCompressedFieldMajorWithExtraFields) {
  // x y z rgb; field-major payload; hand-compressed as literal runs only.
  const int n = 3;
  std::string planar;
  for (float v : {1.f, 2.f, 3.f}) Put<float>(&planar, v);        // x
  for (float v : {4.f, 5.f, 6.f}) Put<float>(&planar, v);        // y
  for (float v : {7.f, 8.f, 9.f}) Put<float>(&planar, v);        // z
  for (std::uint32_t v : {1u, 2u, 3u}) Put<std::uint32_t>(&planar, v);  // rgb
  std::string lzf;
  for (std::size_t i = 0; i < planar.size(); i += 32) {
    std::size_t len = std::min<std::size_t>(32, planar.size() - i);
    lzf += static_cast<char>(len - 1);
    lzf += planar.substr(i, len);
  }
  std::string bytes = PclHeader("x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", n, "binary_compressed");
  Put<std::uint32_t>(&bytes, static_cast<std::uint32_t>(lzf.size()));
  Put<std::uint32_t>(&bytes, static_cast<std::uint32_t>(planar.size()));
  bytes += lzf;
  auto c = ParsePointCloud(bytes, CloudFormat::kPcd, "c.pcd");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->xyz, (std::vector<float>{1, 4, 7, 2, 5, 8, 3, 6, 9}));
  // The same payload through our compressor (back references).
  std::string bytes2 = PclHeader("x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", n, "binary_compressed");
  std::string packed = LzfCompress(planar);
  Put<std::uint32_t>(&bytes2, static_cast<std::uint32_t>(packed.size()));
  Put<std::uint32_t>(&bytes2, static_cast<std::uint32_t>(planar.size()));
  c = ParsePointCloud(bytes2 + packed, CloudFormat::kPcd, "c.pcd");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->xyz, (std::vector<float>{1, 4, 7, 2, 5, 8, 3, 6, 9}));
}

TEST(formats_PcdMalformed, Variants) {
  const std::string ok_header = PclHeader("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary");
  std::string truncated = ok_header + std::string(20, '\0');
  std::string compressed_hdr = PclHeader("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_compressed");
  std::string bad_sizes = compressed_hdr;
  Put<std::uint32_t>(&bad_sizes, 4);
  Put<std::uint32_t>(&bad_sizes, 100);
  bad_sizes += "abcd";
  std::string too_big = compressed_hdr;
  Put<std::uint32_t>(&too_big, 1000);
  Put<std::uint32_t>(&too_big, 24);
  too_big += "ab";
  std::string bad_stream = compressed_hdr;
  Put<std::uint32_t>(&bad_stream, 3);
  Put<std::uint32_t>(&bad_stream, 24);
  bad_stream += std::string("\x00" "a\x3f", 3);
  struct Case {
    std::string bytes;
    absl::StatusCode code;
    std::string substr;
  };
  std::vector<Case> cases = {
      {truncated, kInvalid, "PCD binary data truncated: header announces 2 points of 12 bytes, file has 20 bytes"},
      {"VERSION 0.7\nFIELDS x y z\n", kInvalid, "no DATA line"},
      {"VERSION 0.5\nFIELDS x y z\nDATA ascii\n", kUnimplemented, "version"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA binary_lzma\n", kUnimplemented,
       "binary_lzma"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", kInvalid,
       "SIZE has 2 entries for 3 fields"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", kInvalid, "SIZE"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", kInvalid,
       "float of SIZE 2"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nPOINTS 1\nDATA ascii\n1 2 3\n", kInvalid, "TYPE"},
      {"VERSION 0.7\nFIELDS x y w\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", kInvalid,
       "no field z"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n", kInvalid,
       "does not match POINTS 2"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 0\nPOINTS 1\nDATA ascii\n1 2 3\n", kInvalid,
       "COUNT"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 4611686018427387904\nPOINTS 1\nDATA "
       "binary\n",
       kInvalid, "overflows"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 18446744073709551615\nDATA binary\n", kInvalid,
       "overflows"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1000000000000\nDATA binary\n", kInvalid,
       "truncated"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n4 5\n", kInvalid,
       "PCD ascii data truncated: header announces 2 points, the file ends in point 1"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 two 3\n", kInvalid,
       "PCD point 0: y is not a number"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nBOGUS 1\nDATA ascii\n", kInvalid, "unknown keyword"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nDATA ascii\n", kInvalid, "neither POINTS nor WIDTH"},
      {compressed_hdr + "abc", kInvalid, "no room for the two sizes"},
      {bad_sizes, kInvalid, "uncompressed size 100 does not match 2 points of 12 bytes"},
      {too_big, kInvalid, "1000 compressed bytes announced, 2 in the file"},
      {bad_stream, kInvalid, "PCD binary_compressed: LZF"},
  };
  for (const Case& c : cases) {
    auto r = ParsePointCloud(c.bytes, CloudFormat::kPcd, "bad.pcd");
    EXPECT_EQ(r.status().code(), c.code) << c.bytes.substr(0, 120) << " -> " << r.status();
    EXPECT_THAT(Msg(r.status()), HasSubstr("bad.pcd: ")) << c.bytes.substr(0, 80);
    EXPECT_THAT(Msg(r.status()), HasSubstr(c.substr)) << c.bytes.substr(0, 120) << " -> " << r.status();
  }
}

TEST(formats_PcdMalformed, CompressedSizeThatNoStreamCouldReach) {
  // 1 compressed byte cannot expand to 1.2 GB: refused before allocating.
  std::string bytes = PclHeader("x y z", "4 4 4", "F F F", "1 1 1", 100000000, "binary_compressed");
  Put<std::uint32_t>(&bytes, 1);
  Put<std::uint32_t>(&bytes, 1200000000u);
  bytes += '\0';
  EXPECT_ERROR(ParsePointCloud(bytes, CloudFormat::kPcd, "huge.pcd"), kInvalid, "huge.pcd: ");
}

}  // namespace
}  // namespace ogskel::io
