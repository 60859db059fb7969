#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/point_cloud_io.h"
#include "test_util.h"

namespace ogskel::io {
namespace {

using ::testing::HasSubstr;
using testing::Msg;
using testing::Put;
using testing::RandomCloud;

constexpr auto kInvalid = absl::StatusCode::kInvalidArgument;

TEST(formats_PlyRoundTrip, AllEncodings) {
  PointCloud c = RandomCloud(1000, 7);
  for (CloudEncoding enc : {CloudEncoding::kBinary, CloudEncoding::kBinaryBigEndian, CloudEncoding::kAscii}) {
    absl::StatusOr<std::string> bytes = SerializePointCloud(c.view(), CloudFormat::kPly, enc);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    CloudFileInfo info;
    absl::StatusOr<PointCloud> back = ParsePointCloud(*bytes, CloudFormat::kAuto, "rt.ply", &info);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(info.format, CloudFormat::kPly);
    // Shortest round-trip text makes even ascii bit-exact.
    EXPECT_EQ(back->xyz, c.xyz) << info.variant;
  }
}

TEST(formats_PlyRoundTrip, VariantNames) {
  PointCloud c = RandomCloud(3, 1);
  std::vector<std::pair<CloudEncoding, std::string>> cases = {
      {CloudEncoding::kBinary, "binary_little_endian"},
      {CloudEncoding::kBinaryBigEndian, "binary_big_endian"},
      {CloudEncoding::kAscii, "ascii"}};
  for (const auto& [enc, name] : cases) {
    CloudFileInfo info;
    auto back = ParsePointCloud(*SerializePointCloud(c.view(), CloudFormat::kPly, enc),
                                CloudFormat::kPly, "v.ply", &info);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(info.variant, name);
  }
}

TEST(formats_PlyRoundTrip, EmptyCloud) {
  PointCloud c;
  auto bytes = SerializePointCloud(c.view(), CloudFormat::kPly);
  ASSERT_TRUE(bytes.ok());
  auto back = ParsePointCloud(*bytes, CloudFormat::kPly, "e.ply");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->size(), 0u);
}

TEST(formats_PlyRoundTrip, ThroughFile) {
  PointCloud c = RandomCloud(500, 3);
  std::string path = testing::TempPath("cloud.ply");
  ASSERT_TRUE(WritePointCloud(path, c.view()).ok());
  CloudFileInfo info;
  auto back = ReadPointCloud(path, CloudFormat::kAuto, &info);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->xyz, c.xyz);
  EXPECT_EQ(info.variant, "binary_little_endian");
}

TEST(formats_PlyRead, NotFoundNamesPath) {
  auto r = ReadPointCloud("/nonexistent/dir/cloud.ply");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(Msg(r.status()), HasSubstr("/nonexistent/dir/cloud.ply"));
}

// Test-side PLY writer for arbitrary property types and encodings.
struct Prop {
  std::string type;
  std::string name;
};

void PutTyped(std::string* out, const std::string& type, double v, bool big) {
  if (type == "char" || type == "int8") return Put<std::int8_t>(out, static_cast<std::int8_t>(v), big);
  if (type == "uchar" || type == "uint8") return Put<std::uint8_t>(out, static_cast<std::uint8_t>(v), big);
  if (type == "short" || type == "int16") return Put<std::int16_t>(out, static_cast<std::int16_t>(v), big);
  if (type == "ushort" || type == "uint16") return Put<std::uint16_t>(out, static_cast<std::uint16_t>(v), big);
  if (type == "int" || type == "int32") return Put<std::int32_t>(out, static_cast<std::int32_t>(v), big);
  if (type == "uint" || type == "uint32") return Put<std::uint32_t>(out, static_cast<std::uint32_t>(v), big);
  if (type == "float" || type == "float32") return Put<float>(out, static_cast<float>(v), big);
  if (type == "double" || type == "float64") return Put<double>(out, v, big);
  ADD_FAILURE() << "bad type " << type;
}

std::string MakePly(const std::string& encoding, const std::vector<Prop>& props,
                    const std::vector<std::vector<double>>& rows, const std::string& before = "",
                    const std::string& after = "", const std::string& before_data = "",
                    const std::string& after_data = "") {
  std::ostringstream h;
  h << "ply\nformat " << encoding << " 1.0\ncomment test\n" << before << "element vertex " << rows.size() << "\n";
  for (const Prop& p : props) h << "property " << p.type << " " << p.name << "\n";
  h << after << "end_header\n";
  std::string out = h.str() + before_data;
  bool big = encoding == "binary_big_endian";
  for (const auto& row : rows) {
    for (std::size_t j = 0; j < props.size(); ++j) {
      if (encoding == "ascii") {
        std::ostringstream t;
        t.precision(17);
        t << row[j];
        out += t.str();
        out += j + 1 < props.size() ? " " : "\n";
      } else {
        PutTyped(&out, props[j].type, row[j], big);
      }
    }
  }
  return out + after_data;
}

const std::vector<std::string> kEncodings = {"ascii", "binary_little_endian", "binary_big_endian"};

TEST(formats_PlyRead, EveryPropertyTypeAndEncoding) {
  const std::vector<std::string> types = {"char",  "int8",   "uchar", "uint8",  "short",   "int16",
                                          "ushort", "uint16", "int",   "int32",  "uint",    "uint32",
                                          "float", "float32", "double", "float64"};
  for (const std::string& enc : kEncodings) {
    for (const std::string& t : types) {
      bool is_unsigned = t[0] == 'u';
      std::vector<std::vector<double>> rows = {{1, 2, 3}, {4, 5, 6}, {is_unsigned ? 7.0 : -7.0, 8, 127}};
      std::string bytes = MakePly(enc, {{t, "x"}, {t, "y"}, {t, "z"}}, rows);
      auto c = ParsePointCloud(bytes, CloudFormat::kPly, "types.ply");
      ASSERT_TRUE(c.ok()) << enc << " " << t << ": " << c.status();
      ASSERT_EQ(c->size(), 3u) << enc << " " << t;
      for (std::size_t i = 0; i < 3; ++i) {
        for (std::size_t a = 0; a < 3; ++a) {
          EXPECT_EQ(c->xyz[3 * i + a], static_cast<float>(rows[i][a])) << enc << " " << t;
        }
      }
    }
  }
}

TEST(formats_PlyRead, DoubleValuesConvertedToFloat) {
  for (const std::string& enc : kEncodings) {
    std::vector<std::vector<double>> rows = {{0.1, 1e-3, 123456.789}, {-2.5, 1e10, 3.14159265358979}};
    auto c = ParsePointCloud(MakePly(enc, {{"double", "x"}, {"double", "y"}, {"double", "z"}}, rows),
                             CloudFormat::kPly, "d.ply");
    ASSERT_TRUE(c.ok()) << c.status();
    for (std::size_t i = 0; i < 2; ++i) {
      for (std::size_t a = 0; a < 3; ++a) EXPECT_EQ(c->xyz[3 * i + a], static_cast<float>(rows[i][a]));
    }
  }
}

TEST(formats_PlyRead, DoublesBeyondFloatRangeBecomeInfinity) {
  for (const std::string& enc : kEncodings) {
    auto c = ParsePointCloud(MakePly(enc, {{"double", "x"}, {"double", "y"}, {"double", "z"}},
                                     {{1e300, -1e300, 1e-300}}),
                             CloudFormat::kPly, "big.ply");
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->xyz[0], std::numeric_limits<float>::infinity()) << enc;
    EXPECT_EQ(c->xyz[1], -std::numeric_limits<float>::infinity()) << enc;
    EXPECT_EQ(c->xyz[2], 0.0f) << enc;
  }
}

TEST(formats_PlyRead, ExtraPropertiesAnyOrder) {
  for (const std::string& enc : kEncodings) {
    std::vector<Prop> props = {{"uchar", "red"}, {"float", "z"}, {"double", "nx"},
                               {"float", "x"},   {"int", "id"},  {"float", "y"}, {"uchar", "alpha"}};
    std::vector<std::vector<double>> rows = {{255, 3, 0.5, 1, 10, 2, 1}, {0, 6, -0.5, 4, 11, 5, 0}};
    auto c = ParsePointCloud(MakePly(enc, props, rows), CloudFormat::kPly, "extra.ply");
    ASSERT_TRUE(c.ok()) << enc << ": " << c.status();
    EXPECT_EQ(c->xyz, (std::vector<float>{1, 2, 3, 4, 5, 6})) << enc;
  }
}

TEST(formats_PlyRead, ExtraElementsBeforeAndAfterIncludingFaces) {
  for (const std::string& enc : kEncodings) {
    bool big = enc == "binary_big_endian";
    std::string before =
        "element camera 2\nproperty float view_px\nproperty short cam_id\n"
        "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n";
    std::string after = "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
                        "element face2 1\nproperty list int uint vertex_index\n";
    std::string before_data, after_data;
    if (enc == "ascii") {
      before_data = "1.5 3\n2.5 4\n3 0 1 2 9\n4 0 1 2 3 8\n";
      after_data = "0 1\n3 0 1 2\n";
    } else {
      for (int i = 0; i < 2; ++i) {
        Put<float>(&before_data, 1.5f + static_cast<float>(i), big);
        Put<std::int16_t>(&before_data, static_cast<std::int16_t>(3 + i), big);
      }
      Put<std::uint8_t>(&before_data, 3);
      for (int v : {0, 1, 2}) Put<std::int32_t>(&before_data, v, big);
      Put<std::uint8_t>(&before_data, 9);
      Put<std::uint8_t>(&before_data, 4);
      for (int v : {0, 1, 2, 3}) Put<std::int32_t>(&before_data, v, big);
      Put<std::uint8_t>(&before_data, 8);
      Put<std::int32_t>(&after_data, 0, big);
      Put<std::int32_t>(&after_data, 1, big);
      Put<std::int32_t>(&after_data, 3, big);
      for (std::uint32_t v : {0u, 1u, 2u}) Put<std::uint32_t>(&after_data, v, big);
    }
    auto c = ParsePointCloud(MakePly(enc, {{"float", "x"}, {"float", "y"}, {"float", "z"}},
                                     {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, before, after, before_data,
                                     after_data),
                             CloudFormat::kPly, "faces.ply");
    ASSERT_TRUE(c.ok()) << enc << ": " << c.status();
    EXPECT_EQ(c->xyz, (std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8, 9})) << enc;
  }
}

TEST(formats_PlyRead, ListPropertyInsideVertex) {
  for (const std::string& enc : {std::string("ascii"), std::string("binary_little_endian")}) {
    std::string bytes = "ply\nformat " + enc +
                        " 1.0\nelement vertex 2\nproperty float x\nproperty list uchar float "
                        "extra\nproperty float y\nproperty float z\nend_header\n";
    if (enc == "ascii") {
      bytes += "1 2 9 9 2 3\n4 0 5 6\n";
    } else {
      Put<float>(&bytes, 1);
      Put<std::uint8_t>(&bytes, 2);
      Put<float>(&bytes, 9);
      Put<float>(&bytes, 9);
      Put<float>(&bytes, 2);
      Put<float>(&bytes, 3);
      Put<float>(&bytes, 4);
      Put<std::uint8_t>(&bytes, 0);
      Put<float>(&bytes, 5);
      Put<float>(&bytes, 6);
    }
    auto c = ParsePointCloud(bytes, CloudFormat::kPly, "list.ply");
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->xyz, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  }
}

TEST(formats_PlyRead, CrLfHeaderAndStrideFastPathOff) {
  std::string bytes =
      "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty "
      "float y\r\nproperty float z\r\nproperty float w\r\nend_header\r\n";
  for (float v : {1.f, 2.f, 3.f, 0.f, 4.f, 5.f, 6.f, 0.f}) Put<float>(&bytes, v);
  auto c = ParsePointCloud(bytes, CloudFormat::kAuto, "crlf.bin");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->xyz, (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

std::string Header(const std::string& body) { return "ply\nformat binary_little_endian 1.0\n" + body; }

TEST(formats_PlyMalformed, TruncatedBinaryNamesFileAndSizes) {
  PointCloud c = RandomCloud(1000, 2);
  std::string bytes = *SerializePointCloud(c.view(), CloudFormat::kPly);
  bytes.resize(bytes.size() - 12);
  auto r = ParsePointCloud(bytes, CloudFormat::kPly, "cloud.ply");
  EXPECT_EQ(r.status().code(), kInvalid);
  EXPECT_THAT(Msg(r.status()),
              HasSubstr("cloud.ply: vertex data truncated: header announces 1000 vertices of 12 "
                        "bytes, file has 11988 bytes after the header"));
}

TEST(formats_PlyMalformed, Variants) {
  struct Case {
    std::string bytes;
    absl::StatusCode code;
    std::string substr;
  };
  std::string huge = Header(
      "element vertex 18446744073709551615\nproperty float x\nproperty float y\nproperty float "
      "z\nend_header\n");
  huge += std::string(24, '\0');
  std::string big_list = Header(
      "element face 1\nproperty list uint int vertex_indices\nelement vertex 1\nproperty float "
      "x\nproperty float y\nproperty float z\nend_header\n");
  Put<std::uint32_t>(&big_list, 0xffffffffu);
  big_list += std::string(12, '\0');
  std::vector<Case> cases = {
      {"plx\nformat ascii 1.0\nend_header\n", kInvalid, "does not start with \"ply\""},
      {"", kInvalid, "does not start"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", kInvalid, "no end_header"},
      {"ply\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
       kInvalid, "no format line"},
      {"ply\nformat binary_middle_endian 1.0\nend_header\n", kInvalid, "unknown encoding"},
      {"ply\nformat ascii 2.0\nend_header\n", absl::StatusCode::kUnimplemented, "version"},
      {Header("element vertex -5\nend_header\n"), kInvalid, "element count"},
      {Header("element vertex 1\nproperty float128 x\nend_header\n"), kInvalid, "unknown property type"},
      {Header("property float x\nend_header\n"), kInvalid, "property before any element"},
      {Header("element vertex 1\nproperty list float int x\nend_header\n"), kInvalid,
       "count type must be an integer"},
      {Header("frobnicate\nend_header\n"), kInvalid, "unknown keyword"},
      {Header("element vertex 1\nproperty float x\nproperty float y\nend_header\n" + std::string(8, '\0')),
       kInvalid, "no property z"},
      {Header("element face 0\nend_header\n"), kInvalid, "no vertex element"},
      {huge, kInvalid, "vertex data truncated"},
      {big_list, kInvalid, "face data truncated"},
      {"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty "
       "float z\nend_header\n1 2 3\n4 5\n",
       kInvalid, "line 9 (vertex 1): too few values for the 3 properties of vertex"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
       "float z\nend_header\n1 2 3\n4 5\n6 7 8\n",
       kInvalid, "line 9 (vertex 1): too few values for the 3 properties of vertex (a missing column?)"},
      {"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty "
       "float z\nend_header\n1 2 3 4\n5 6\n",
       kInvalid, "line 8 (vertex 0): more values than the 3 properties of vertex: \"4\" (an extra column?)"},
      {"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty "
       "float z\nend_header\n1 2 3\n\n4 5 6 7\n",
       kInvalid, "line 10 (vertex 1): more values"},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int v\nelement vertex 1\nproperty "
       "float x\nproperty float y\nproperty float z\nend_header\n3 1 2 3 4\n1 2 3\n",
       kInvalid, "line 10 (face 0): more values than the 1 properties of face"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty "
       "float z\nend_header\n1 abc 3\n",
       kInvalid, "line 8 (vertex 0): property y: not a number: \"abc\""},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int v\nelement vertex 1\nproperty "
       "float x\nproperty float y\nproperty float z\nend_header\n-3 1 2 3\n1 2 3\n",
       kInvalid, "bad length"},
  };
  for (const Case& c : cases) {
    auto r = ParsePointCloud(c.bytes, CloudFormat::kPly, "bad.ply");
    EXPECT_EQ(r.status().code(), c.code) << c.bytes.substr(0, 80) << " -> " << r.status();
    EXPECT_THAT(Msg(r.status()), HasSubstr("bad.ply: ")) << c.bytes.substr(0, 80);
    EXPECT_THAT(Msg(r.status()), HasSubstr(c.substr)) << c.bytes.substr(0, 80);
  }
}

TEST(formats_PlyMalformed, EveryPrefixOfAValidFileFailsCleanly) {
  for (const std::string& enc : kEncodings) {
    std::string bytes = MakePly(enc, {{"float", "x"}, {"double", "y"}, {"short", "z"}},
                                {{1, 2, 3}, {4, 5, 6}}, "element face 1\nproperty list uchar int vi\n",
                                "", enc == "ascii" ? "2 0 1\n" : std::string("\x02\0\0\0\0\x01\0\0\0", 9));
    ASSERT_TRUE(ParsePointCloud(bytes, CloudFormat::kPly, "ok.ply").ok()) << enc;
    for (std::size_t n = 0; n + 1 < bytes.size(); ++n) {
      auto r = ParsePointCloud(bytes.substr(0, n), CloudFormat::kPly, "prefix.ply");
      if (enc == "ascii" && r.ok()) continue;  // a cut number may still parse
      ASSERT_FALSE(r.ok()) << enc << " prefix " << n;
      EXPECT_THAT(Msg(r.status()), HasSubstr("prefix.ply: "));
    }
  }
}

TEST(formats_PlyMalformed, WriterRejectsCompressed) {
  PointCloud c = RandomCloud(2);
  EXPECT_FALSE(SerializePointCloud(c.view(), CloudFormat::kPly, CloudEncoding::kBinaryCompressed).ok());
}

// Optional: the real scans in ../shared/data.
std::vector<std::filesystem::path> SharedPlys() {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(OGSKEL_SHARED_DATA, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(OGSKEL_SHARED_DATA, ec)) {
    if (e.path().extension() == ".ply") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(formats_PlySharedData, EveryFileParsesWithItsHeaderCount) {
  auto files = SharedPlys();
  if (files.empty()) GTEST_SKIP() << "no shared data at " << OGSKEL_SHARED_DATA;
  for (const auto& path : files) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::uint64_t announced = 0;
    while (std::getline(in, line) && line != "end_header") {
      if (line.rfind("element vertex ", 0) == 0) announced = std::stoull(line.substr(15));
    }
    CloudFileInfo info;
    auto c = ReadPointCloud(path.string(), CloudFormat::kAuto, &info);
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->size(), announced) << path;
    EXPECT_GT(c->size(), 0u);
    EXPECT_TRUE(ValidatePointCloud(c->view()).ok()) << path;
  }
}

TEST(formats_PlySharedData, ParseSpeedOfOneMillionPoints) {
  std::string path = std::string(OGSKEL_SHARED_DATA) + "/stanford_dragon_vrip_sampled_1M.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  // Informational only: prints the time, asserts nothing about it.
  double best_read = 1e9, best_parse = 1e9;
  for (int rep = 0; rep < 5; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    auto c = ReadPointCloud(path);
    auto t1 = std::chrono::steady_clock::now();
    ASSERT_TRUE(c.ok()) << c.status();
    ASSERT_EQ(c->size(), 1000000u);
    best_read = std::min(best_read, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (int rep = 0; rep < 5; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    auto c = ParsePointCloud(bytes, CloudFormat::kAuto, path);
    auto t1 = std::chrono::steady_clock::now();
    ASSERT_TRUE(c.ok());
    best_parse = std::min(best_parse, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::printf("[ timing ] 1M-point binary PLY: ReadPointCloud %.2f ms, ParsePointCloud %.2f ms (best of 5)\n",
              best_read, best_parse);
}

}  // namespace
}  // namespace ogskel::io
