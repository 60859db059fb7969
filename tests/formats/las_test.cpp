#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "test_util.h"

namespace ogskel::io {
namespace {

using ::testing::HasSubstr;
using testing::Msg;
using testing::RandomCloud;

constexpr auto kInvalid = absl::StatusCode::kInvalidArgument;
constexpr auto kUnimplemented = absl::StatusCode::kUnimplemented;

template <typename T>
void At(std::string* s, std::size_t off, T v) {
  std::memcpy(s->data() + off, &v, sizeof(T));
}

struct LasSpec {
  int minor = 2;
  int format = 0;
  int record = 20;
  std::size_t vlr_bytes = 0;
  double scale[3] = {0.01, 0.001, 0.5};
  double offset[3] = {1000, -20, 3};
  bool legacy_count = true;  // also fill the 32-bit count (1.4)
  std::vector<std::array<std::int32_t, 3>> points;
};

std::string MakeLas(const LasSpec& s) {
  std::size_t header = s.minor <= 2 ? 227 : s.minor == 3 ? 235 : 375;
  std::string out(header + s.vlr_bytes, '\0');
  std::memcpy(out.data(), "LASF", 4);
  out[24] = 1;
  out[25] = static_cast<char>(s.minor);
  At<std::uint16_t>(&out, 94, static_cast<std::uint16_t>(header));
  At<std::uint32_t>(&out, 96, static_cast<std::uint32_t>(header + s.vlr_bytes));
  out[104] = static_cast<char>(s.format);
  At<std::uint16_t>(&out, 105, static_cast<std::uint16_t>(s.record));
  if (s.minor < 4 || s.legacy_count) At<std::uint32_t>(&out, 107, static_cast<std::uint32_t>(s.points.size()));
  for (int a = 0; a < 3; ++a) {
    At<double>(&out, 131 + 8 * a, s.scale[a]);
    At<double>(&out, 155 + 8 * a, s.offset[a]);
  }
  if (s.minor >= 4) At<std::uint64_t>(&out, 247, s.points.size());
  std::mt19937 rng(9);
  for (const auto& p : s.points) {
    std::string rec(static_cast<std::size_t>(s.record), '\0');
    for (char& c : rec) c = static_cast<char>(rng() & 0xff);  // other attributes: noise
    for (int a = 0; a < 3; ++a) At<std::int32_t>(&rec, 4 * static_cast<std::size_t>(a), p[a]);
    out += rec;
  }
  return out;
}

std::vector<std::array<std::int32_t, 3>> SomeInts() {
  return {{0, 0, 0}, {100, -200, 3}, {-2147483647, 2147483647, 17}, {12345, 67890, -5}};
}

void ExpectPoints(const PointCloud& c, const LasSpec& s) {
  ASSERT_EQ(c.size(), s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(c.xyz[3 * i + a], static_cast<float>(s.points[i][a] * s.scale[a] + s.offset[a]))
          << "point " << i << " axis " << a;
    }
  }
}

TEST(formats_LasRead, VersionsAndPointFormatsWithScaleAndOffset) {
  struct Variant {
    int minor, format, record;
  };
  const std::vector<Variant> variants = {
      {0, 0, 20}, {0, 1, 28}, {1, 1, 28}, {2, 2, 26}, {2, 3, 34}, {2, 3, 40},  // extra bytes
      {3, 4, 57}, {3, 5, 63}, {4, 0, 20}, {4, 6, 30}, {4, 7, 36}, {4, 8, 38},  {4, 9, 59}, {4, 10, 67}};
  for (const Variant& v : variants) {
    LasSpec s;
    s.minor = v.minor;
    s.format = v.format;
    s.record = v.record;
    s.vlr_bytes = 54 + 16;  // one VLR header + payload, skipped via the offset
    s.points = SomeInts();
    CloudFileInfo info;
    auto c = ParsePointCloud(MakeLas(s), CloudFormat::kAuto, "v.las", &info);
    ASSERT_TRUE(c.ok()) << v.minor << "/" << v.format << ": " << c.status();
    ExpectPoints(*c, s);
    EXPECT_EQ(info.format, CloudFormat::kLas);
    EXPECT_EQ(info.variant, "LAS 1." + std::to_string(v.minor) + " format " + std::to_string(v.format));
  }
}

TEST(formats_LasRead, Las14UsesThe64BitCount) {
  LasSpec s;
  s.minor = 4;
  s.format = 6;
  s.record = 30;
  s.legacy_count = false;  // formats 6-10 leave the legacy count 0
  s.points = SomeInts();
  auto c = ParsePointCloud(MakeLas(s), CloudFormat::kLas, "n.las");
  ASSERT_TRUE(c.ok()) << c.status();
  ExpectPoints(*c, s);
}

TEST(formats_LasRoundTrip, WithinScale) {
  for (float extent : {1.0f, 100.0f, 1e5f}) {
    PointCloud c = RandomCloud(2000, 31, extent);
    for (float& v : c.xyz) v += 5000.0f;  // off-origin, like real surveys
    auto bytes = SerializePointCloud(c.view(), CloudFormat::kLas);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    CloudFileInfo info;
    auto back = ParsePointCloud(*bytes, CloudFormat::kAuto, "r.las", &info);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(info.variant, "LAS 1.2 format 0");
    ASSERT_EQ(back->size(), c.size());
    double scale;
    std::memcpy(&scale, bytes->data() + 131, 8);
    EXPECT_GT(scale, 0);
    EXPECT_LE(scale, std::max(extent / 1e8, 1e-7));
    for (std::size_t i = 0; i < c.xyz.size(); ++i) {
      // Half a scale step, plus the float rounding on the way back (of the
      // point relative to the origin the reader chose).
      const double got = back->origin[i % 3] + back->xyz[i];
      double tol = scale / 2 + std::abs(back->xyz[i]) * 1.2e-7;
      ASSERT_NEAR(got, c.xyz[i], tol) << i;
    }
  }
}

TEST(formats_LasRoundTrip, ThroughFileAndEmptyCloud) {
  PointCloud c = RandomCloud(10, 2);
  std::string path = testing::TempPath("c.las");
  ASSERT_TRUE(WritePointCloud(path, c.view()).ok());
  auto back = ReadPointCloud(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->size(), 10u);
  PointCloud empty;
  auto bytes = SerializePointCloud(empty.view(), CloudFormat::kLas);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(bytes->size(), 227u);
  auto e = ParsePointCloud(*bytes, CloudFormat::kLas, "e.las");
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->size(), 0u);
  c.xyz[4] = std::nanf("");
  EXPECT_EQ(SerializePointCloud(c.view(), CloudFormat::kLas).status().code(), kInvalid);
  EXPECT_EQ(SerializePointCloud(c.view(), CloudFormat::kLas, CloudEncoding::kAscii).status().code(), kInvalid);
}

TEST(formats_LasMalformed, Variants) {
  LasSpec s;
  s.points = SomeInts();
  const std::string good = MakeLas(s);
  auto with = [&](std::size_t off, auto v) {
    std::string b = good;
    At(&b, off, v);
    return b;
  };
  struct Case {
    std::string bytes;
    absl::StatusCode code;
    std::string substr;
  };
  std::string laz = good;
  laz[104] = static_cast<char>(0x83);
  std::vector<Case> cases = {
      {"LASX" + good.substr(4), kInvalid, "does not start with \"LASF\""},
      {good.substr(0, 100), kInvalid, "LAS header truncated: file has 100 bytes"},
      {good.substr(0, good.size() - 1), kInvalid,
       "LAS point data truncated: header announces 4 points of 20 bytes, file has 79 bytes after the offset "
       "to point data"},
      {with(107, std::uint32_t{0xffffffffu}), kInvalid, "announces 4294967295 points"},
      {laz, kUnimplemented, "LAZ"},
      {with(24, std::uint8_t{2}), kUnimplemented, "LAS version 2.2"},
      {with(25, std::uint8_t{5}), kUnimplemented, "LAS version 1.5"},
      {with(104, std::uint8_t{11}), kUnimplemented, "point data format 11"},
      {with(105, std::uint16_t{19}), kInvalid, "record length 19 is below the 20"},
      {with(94, std::uint16_t{200}), kInvalid, "header size 200 is below"},
      {with(96, std::uint32_t{100}), kInvalid, "inside the 227-byte header"},
      {with(96, std::uint32_t{1u << 30}), kInvalid, "beyond the end of the file"},
      {with(131, 0.0), kInvalid, "x scale 0"},
      {with(171, std::nan("")), kInvalid, "z scale"},
  };
  for (const Case& c : cases) {
    auto r = ParsePointCloud(c.bytes, CloudFormat::kLas, "bad.las");
    EXPECT_EQ(r.status().code(), c.code) << c.substr << " -> " << r.status();
    EXPECT_THAT(Msg(r.status()), HasSubstr("bad.las: ")) << c.substr;
    EXPECT_THAT(Msg(r.status()), HasSubstr(c.substr)) << r.status();
  }
  // A 1.4 header with a huge 64-bit count.
  LasSpec s14;
  s14.minor = 4;
  s14.points = SomeInts();
  std::string b14 = MakeLas(s14);
  At<std::uint64_t>(&b14, 247, ~std::uint64_t{0});
  EXPECT_ERROR(ParsePointCloud(b14, CloudFormat::kLas, "bad.las"), kInvalid, "bad.las: LAS point data truncated");
  // 1.4 header cut below 375 bytes.
  EXPECT_ERROR(ParsePointCloud(b14.substr(0, 300), CloudFormat::kLas, "bad.las"), kInvalid,
               "bad.las: LAS header truncated");
}

// ---- Format selection and robustness across all formats -------------------

TEST(formats_CloudFormats, NamesAndSelection) {
  for (const char* n : {"ply", "xyz", "pcd", "las", "auto"}) {
    auto f = ParseCloudFormat(n);
    ASSERT_TRUE(f.ok()) << n;
    EXPECT_EQ(CloudFormatName(*f), n);
  }
  EXPECT_EQ(*ParseCloudFormat("csv"), CloudFormat::kXyz);
  EXPECT_EQ(*ParseCloudFormat("txt"), CloudFormat::kXyz);
  EXPECT_FALSE(ParseCloudFormat("e57").ok());
  PointCloud c = RandomCloud(5);
  EXPECT_FALSE(WritePointCloud(testing::TempPath("c.e57"), c.view()).ok());
  EXPECT_ERROR(ParsePointCloud(std::string("\x01\x02\x03", 3), CloudFormat::kAuto, "blob"), kInvalid,
               "blob: unknown point cloud format");
  EXPECT_ERROR(ParsePointCloud("", CloudFormat::kAuto, "empty"), kInvalid, "empty: empty file");
  // Unknown extension, text content: read as XYZ.
  auto t = ParsePointCloud("1 2 3\n", CloudFormat::kAuto, "points.dat");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->size(), 1u);
  // A '#'-commented XYZ file is not mistaken for PCD.
  CloudFileInfo info;
  ASSERT_TRUE(ParsePointCloud("# hello\n1 2 3\n", CloudFormat::kAuto, "p.txt", &info).ok());
  EXPECT_EQ(info.format, CloudFormat::kXyz);
  // Extension files are written in the chosen format.
  for (const char* ext : {"ply", "xyz", "txt", "csv", "pcd", "las"}) {
    std::string path = testing::TempPath(std::string("w.") + ext);
    ASSERT_TRUE(WritePointCloud(path, c.view()).ok()) << ext;
    auto back = ReadPointCloud(path, CloudFormat::kAuto, &info);
    ASSERT_TRUE(back.ok()) << ext << ": " << back.status();
    EXPECT_EQ(back->size(), 5u);
  }
  EXPECT_EQ(ReadPointCloud("/nonexistent/x.las").status().code(), absl::StatusCode::kNotFound);
  EXPECT_FALSE(ReadPointCloud("/").ok());
}

// Cheap deterministic fuzzing: truncations and byte flips of valid files of
// every format must give a value or an error naming the file, never a crash
// (run under ASan/UBSan too).
TEST(formats_CloudFormats, MutatedFilesNeverCrash) {
  PointCloud c = RandomCloud(40, 77);
  std::vector<std::pair<CloudFormat, std::string>> seeds;
  for (CloudEncoding e : {CloudEncoding::kBinary, CloudEncoding::kBinaryBigEndian, CloudEncoding::kAscii}) {
    seeds.emplace_back(CloudFormat::kPly, *SerializePointCloud(c.view(), CloudFormat::kPly, e));
  }
  for (CloudEncoding e : {CloudEncoding::kBinary, CloudEncoding::kBinaryCompressed, CloudEncoding::kAscii}) {
    seeds.emplace_back(CloudFormat::kPcd, *SerializePointCloud(c.view(), CloudFormat::kPcd, e));
  }
  seeds.emplace_back(CloudFormat::kXyz, *SerializePointCloud(c.view(), CloudFormat::kXyz));
  seeds.emplace_back(CloudFormat::kLas, *SerializePointCloud(c.view(), CloudFormat::kLas));
  std::mt19937 rng(1234);
  int failures = 0, successes = 0;
  for (const auto& [format, seed] : seeds) {
    for (int iter = 0; iter < 400; ++iter) {
      std::string b = seed;
      int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) {
        std::size_t pos = rng() % b.size();
        // Bias towards the header, where counts and sizes live.
        if (rng() % 2) pos = rng() % std::min<std::size_t>(b.size(), 300);
        b[pos] = static_cast<char>(rng() % 4 == 0 ? '9' : rng() & 0xff);
      }
      if (rng() % 3 == 0) b.resize(rng() % b.size());
      for (CloudFormat f : {format, CloudFormat::kAuto}) {
        auto r = ParsePointCloud(b, f, "fuzz.bin");
        if (r.ok()) {
          ++successes;
        } else {
          ++failures;
          ASSERT_THAT(Msg(r.status()), HasSubstr("fuzz.bin: "));
        }
      }
    }
  }
  EXPECT_GT(failures, 0);
  EXPECT_GT(successes, 0);
}

TEST(formats_SkeletonFormats, MutatedFilesNeverCrash) {
  Skeleton sk;
  for (int i = 0; i < 12; ++i) {
    SkeletonNode n;
    n.position = {i * 0.5, i * 1.5, -i * 1.0};
    n.weight = i;
    n.radius = 0.25 * i;
    sk.nodes.push_back(n);
    if (i) sk.edges.push_back({static_cast<std::uint32_t>(i - 1), static_cast<std::uint32_t>(i)});
  }
  sk.edges.push_back({0, 5});
  std::mt19937 rng(99);
  for (SkeletonFormat f : {SkeletonFormat::kJson, SkeletonFormat::kPly, SkeletonFormat::kObj, SkeletonFormat::kSwc}) {
    const std::string seed = *SerializeSkeleton(sk, f);
    for (int iter = 0; iter < 300; ++iter) {
      std::string b = seed;
      int flips = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < flips; ++k) {
        const char pool[] = "0123456789-+.e[]{},:\" \n#abc";
        b[rng() % b.size()] = rng() % 2 ? pool[rng() % (sizeof(pool) - 1)] : static_cast<char>(rng() & 0xff);
      }
      if (rng() % 3 == 0) b.resize(rng() % b.size());
      auto r = ParseSkeleton(b, f, "fuzz.sk");
      if (!r.ok()) {
        ASSERT_THAT(Msg(r.status()), HasSubstr("fuzz.sk: ")) << r.status();
      } else {
        for (const auto& e : r->edges) {
          ASSERT_LT(e[0], e[1]);
          ASSERT_LT(e[1], r->nodes.size());
        }
      }
    }
  }
}

}  // namespace
}  // namespace ogskel::io
