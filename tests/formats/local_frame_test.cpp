// Georeferenced clouds: the readers' origin (local_frame.h) and the points
// relative to it.
#include <cmath>
#include <cstring>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/local_frame.h"
#include "ogskel/formats/point_cloud_io.h"
#include "test_util.h"

namespace ogskel::io {
namespace {

using ::testing::HasSubstr;
using testing::Msg;
using testing::Put;
using testing::RandomCloud;

constexpr Origin kShift = {500000, 5400000, 300};

TEST(formats_LocalFrame, OriginOnlyForCloudsFarFromZero) {
  // Near 0 (or straddling it): no origin, the values stay as they are.
  EXPECT_EQ(ChooseOrigin({-1, -1, -1}, {1, 1, 1}), (Origin{0, 0, 0}));
  EXPECT_EQ(ChooseOrigin({0, 0, 0}, {2, 2, 15}), (Origin{0, 0, 0}));
  // Far from it relative to the size: the nearest whole number to the centre.
  EXPECT_EQ(ChooseOrigin({499990.2, 5399990.7, 290}, {500010.2, 5400010.7, 310}),
            (Origin{500000, 5400001, 300}));
  // Flat on an axis: far from 0 as soon as it is off 0.
  EXPECT_EQ(ChooseOrigin({0, 0, 300.25}, {1, 1, 300.25}), (Origin{0, 0, 300}));
  // Beyond 2^53 nothing is exact: left to become inf and be refused.
  EXPECT_EQ(ChooseOrigin({1e300, 0, 0}, {1e300, 1, 1}), (Origin{0, 0, 0}));
  // No finite value on an axis.
  EXPECT_EQ(ChooseOrigin({INFINITY, 0, 0}, {-INFINITY, 1, 1}), (Origin{0, 0, 0}));
}

TEST(formats_LocalFrame, FromLocalKeepsNegativeZeroAndAddsInDouble) {
  EXPECT_TRUE(std::signbit(FromLocal(-0.0, 0)));
  EXPECT_EQ(FromLocal(0.125, 5400000), 5400000.125);
  Skeleton sk;
  sk.nodes.push_back({{1.5, -2, 0.25}, 3, 0.5});
  AddOrigin(kShift, &sk);
  EXPECT_EQ(sk.nodes[0].position, (std::array<double, 3>{500001.5, 5399998, 300.25}));
  EXPECT_EQ(sk.nodes[0].radius, 0.5);
}

// A cloud centred on 0 (so its own origin is 0), as ascii XYZ with every
// coordinate + shift written exactly (17 digits of the exact double sum).
std::string ShiftedXyz(const PointCloud& c, const Origin& shift) {
  std::string out;
  char buf[128];
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g\n", c.xyz[3 * i] + shift[0],
                  c.xyz[3 * i + 1] + shift[1], c.xyz[3 * i + 2] + shift[2]);
    out += buf;
  }
  return out;
}

TEST(formats_LocalFrame, ShiftedTextGivesTheSamePointsRelativeToTheShiftedOrigin) {
  const PointCloud c = RandomCloud(5000, 3, 10.0f);
  auto at0 = ParsePointCloud(ShiftedXyz(c, {0, 0, 0}), CloudFormat::kXyz, "at0.xyz");
  auto far = ParsePointCloud(ShiftedXyz(c, kShift), CloudFormat::kXyz, "far.xyz");
  ASSERT_TRUE(at0.ok() && far.ok());
  EXPECT_EQ(at0->origin, (Origin{0, 0, 0}));
  EXPECT_EQ(far->origin, kShift);
  EXPECT_EQ(far->xyz, at0->xyz);  // bit for bit
  EXPECT_EQ(at0->xyz, c.xyz);
}

TEST(formats_LocalFrame, ShiftedFloat32WouldHaveBeenSnapped) {
  // What the issue saw: absolute float32 at 5,400,000 m has 0.5 m steps.
  const float snapped = static_cast<float>(5400000.3);
  EXPECT_EQ(snapped, 5400000.5f);
  auto far = ParsePointCloud("500000.3 5400000.3 300.3\n500001.1 5400001.1 301.1\n",
                             CloudFormat::kXyz, "far.xyz");
  ASSERT_TRUE(far.ok());
  EXPECT_EQ(far->origin, (Origin{500001, 5400001, 301}));
  EXPECT_NEAR(far->origin[1] + far->xyz[1], 5400000.3, 1e-6);  // not 5400000.5
}

std::string DoublePly(const PointCloud& c, const Origin& shift, bool binary) {
  std::string out = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
                    " 1.0\nelement vertex " + std::to_string(c.size()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  char buf[128];
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double v = c.xyz[3 * i + a] + shift[a];
      if (binary) {
        Put<double>(&out, v);
      } else {
        std::snprintf(buf, sizeof(buf), a == 2 ? "%.17g\n" : "%.17g ", v);
        out += buf;
      }
    }
  }
  return out;
}

TEST(formats_LocalFrame, DoublePlyAsciiAndBinary) {
  const PointCloud c = RandomCloud(1000, 4, 5.0f);
  for (bool binary : {false, true}) {
    auto far = ParsePointCloud(DoublePly(c, kShift, binary), CloudFormat::kPly, "far.ply");
    ASSERT_TRUE(far.ok()) << far.status();
    EXPECT_EQ(far->origin, kShift);
    EXPECT_EQ(far->xyz, c.xyz) << binary;
  }
}

TEST(formats_LocalFrame, DoublePcd) {
  const PointCloud c = RandomCloud(100, 5, 5.0f);
  std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100\nDATA binary\n";
  for (std::size_t i = 0; i < 3 * c.size(); ++i) Put<double>(&pcd, c.xyz[i] + kShift[i % 3]);
  auto far = ParsePointCloud(pcd, CloudFormat::kPcd, "far.pcd");
  ASSERT_TRUE(far.ok()) << far.status();
  EXPECT_EQ(far->origin, kShift);
  EXPECT_EQ(far->xyz, c.xyz);
}

TEST(formats_LocalFrame, LasScaleAndOffsetAppliedBeforeFloat) {
  // Millimetre LAS: the writer's own file, then the same file with the
  // offset moved by the shift (what a projected survey looks like).
  PointCloud c = RandomCloud(500, 6, 5.0f);
  auto bytes = SerializePointCloud(c.view(), CloudFormat::kLas);
  ASSERT_TRUE(bytes.ok());
  std::string far = *bytes;
  for (int a = 0; a < 3; ++a) {
    double offset;
    std::memcpy(&offset, far.data() + 155 + 8 * a, 8);
    offset += kShift[a];
    std::memcpy(far.data() + 155 + 8 * a, &offset, 8);
  }
  auto at0 = ParsePointCloud(*bytes, CloudFormat::kLas, "at0.las");
  auto shifted = ParsePointCloud(far, CloudFormat::kLas, "far.las");
  ASSERT_TRUE(at0.ok() && shifted.ok());
  EXPECT_EQ(at0->origin, (Origin{0, 0, 0}));
  EXPECT_EQ(shifted->origin, kShift);
  for (std::size_t i = 0; i < c.xyz.size(); ++i) {
    ASSERT_NEAR(shifted->xyz[i], at0->xyz[i], 1e-6) << i;  // mm data, well within
  }
}

TEST(formats_LocalFrame, FarFloat32IsRecentredToo) {
  PointCloud c = RandomCloud(100, 7, 1.0f);
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n";
  for (std::size_t i = 0; i < 3 * c.size(); ++i) Put<float>(&ply, c.xyz[i] + 1000.0f);
  auto r = ParsePointCloud(ply, CloudFormat::kPly, "f.ply");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->origin, (Origin{1000, 1000, 1000}));
  for (std::size_t i = 0; i < c.xyz.size(); ++i) {
    EXPECT_EQ(r->origin[i % 3] + r->xyz[i], static_cast<double>(c.xyz[i] + 1000.0f));  // exact
  }
}

// Found by obj_fuzzer: 1.1e40 is a finite double but inf as float32; the
// double path left it in the bounds (no origin), the float path of the round
// trip did not (an origin of 6): the same points read back as other floats.
TEST(formats_LocalFrame, ValuesBeyondFloatRangeAreLeftOutOfTheBoundsLikeInf) {
  auto text = ParsePointCloud("20 1.1e40 0\n1 6 0\n", CloudFormat::kXyz, "big.xyz");
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text->origin, (Origin{0, 6, 0}));
  auto ply = SerializePointCloud(text->view(), CloudFormat::kPly);
  auto back = ParsePointCloud(*ply, CloudFormat::kPly, "back.ply");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->origin, (Origin{0, 0, 0}));
  EXPECT_EQ(back->xyz, text->xyz);
}

// Found by xyz_fuzzer: 0.9999999999 has |centre| < 1 in double (no origin)
// but is 1.0f as float32 (|centre| = 1, extent 0: origin 1), so the round
// trip through float PLY re-centred it and read back other floats.
TEST(formats_LocalFrame, NarrowingAcrossTheThresholdIsSettledOnFirstRead) {
  // The same points as text and as LAS (x = 0 written, the x offset then
  // moved to 0.9999999999: the double path computes X * scale + offset).
  PointCloud c;
  c.xyz = {0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 0.25f};
  auto las = SerializePointCloud(c.view(), CloudFormat::kLas);
  ASSERT_TRUE(las.ok());
  const double offset = 0.9999999999;
  std::memcpy(las->data() + 155, &offset, 8);
  auto from_text = ParsePointCloud("0.9999999999 0 0\n0.9999999999 0.5 0.25\n",
                                   CloudFormat::kXyz, "near1.xyz");
  auto from_las = ParsePointCloud(*las, CloudFormat::kLas, "near1.las");
  // Relative to the origin in double precision, then narrowed.
  const float relative_x = static_cast<float>(0.9999999999 - 1.0);
  for (const auto* first : {&from_text, &from_las}) {
    ASSERT_TRUE(first->ok()) << Msg(first->status());
    EXPECT_EQ((*first)->origin, (Origin{1, 0, 0}));
    EXPECT_EQ((*first)->xyz[0], relative_x);
    EXPECT_EQ((*first)->xyz[3], relative_x);
    auto ply = SerializePointCloud((*first)->view(), CloudFormat::kPly);
    ASSERT_TRUE(ply.ok());
    auto back = ParsePointCloud(*ply, CloudFormat::kPly, "back.ply");
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->origin, (Origin{0, 0, 0}));
    EXPECT_EQ(back->xyz, (*first)->xyz);
  }
}

// Found by las_fuzzer: X * scale + offset near 6e15, where a double's step
// is a whole unit. The reader took the origin from that double but made the
// point relative as X * scale + (offset - origin), which rounds otherwise:
// the point came out at 1.0 instead of 0, and its float re-read took an
// origin of 1, reading back other floats.
TEST(formats_LocalFrame, LasPointsAreRelativeToTheValuesTheOriginCameFrom) {
  PointCloud c;
  c.xyz = {0.0f, 0.0f, 0.0f};
  auto las = SerializePointCloud(c.view(), CloudFormat::kLas);
  ASSERT_TRUE(las.ok());
  const std::int32_t x = -134217728;  // -2^27
  const double scale = -44368300.657868825, offset = 1.5;
  std::memcpy(las->data() + 227, &x, 4);  // the first record's X
  std::memcpy(las->data() + 131, &scale, 8);
  std::memcpy(las->data() + 155, &offset, 8);
  const double value = x * scale + offset;
  ASSERT_GT(std::abs(value), 0x1p52);  // where the double's step is 1
  auto first = ParsePointCloud(*las, CloudFormat::kLas, "far.las");
  ASSERT_TRUE(first.ok()) << Msg(first.status());
  EXPECT_EQ(first->origin[0], value);
  EXPECT_EQ(first->xyz[0], 0.0f);
  auto ply = SerializePointCloud(first->view(), CloudFormat::kPly);
  ASSERT_TRUE(ply.ok());
  auto back = ParsePointCloud(*ply, CloudFormat::kPly, "back.ply");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->origin, (Origin{0, 0, 0}));
  EXPECT_EQ(back->xyz, first->xyz);
}

TEST(formats_PointLimit, HeadersAreCheckedBeforeThePointsAreRead) {
  // The header claims 179M points but the data is not there: the limit
  // answers first, without reading (or allocating for) any point.
  const std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 179000000\n"
                          "property float x\nproperty float y\nproperty float z\nend_header\n";
  auto r = ParsePointCloud(ply, CloudFormat::kPly, "huge.ply", nullptr, 20000000);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(Msg(r.status()),
            "huge.ply: the file holds 179000000 points, more than the limit of 20000000");
  const std::string pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                          "WIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA ascii\n1 2 3\n";
  EXPECT_EQ(ParsePointCloud(pcd, CloudFormat::kPcd, "p.pcd", nullptr, 4).status().code(),
            absl::StatusCode::kOutOfRange);
  PointCloud c = RandomCloud(10);
  auto las = SerializePointCloud(c.view(), CloudFormat::kLas);
  EXPECT_EQ(ParsePointCloud(*las, CloudFormat::kLas, "l.las", nullptr, 9).status().code(),
            absl::StatusCode::kOutOfRange);
  EXPECT_TRUE(ParsePointCloud(*las, CloudFormat::kLas, "l.las", nullptr, 10).ok());
  // Text has no header: it stops at point M + 1.
  EXPECT_THAT(Msg(ParsePointCloud("1 2 3\n4 5 6\n7 8 9\n", CloudFormat::kXyz, "t.xyz", nullptr, 2)
                      .status()),
              HasSubstr("more than the limit of 2"));
  EXPECT_TRUE(ParsePointCloud("1 2 3\n4 5 6\n", CloudFormat::kXyz, "t.xyz", nullptr, 2).ok());
}

}  // namespace
}  // namespace ogskel::io
