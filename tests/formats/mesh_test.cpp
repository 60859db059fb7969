// Mesh files as clouds: OBJ, STL (ascii and binary) and OFF vertices.
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/point_cloud_io.h"
#include "test_util.h"

namespace ogskel::io {
namespace {

using ::testing::HasSubstr;
using testing::Msg;
using testing::Put;

const std::vector<float> kTetra = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};

TEST(formats_MeshRead, ObjVerticesOnly) {
  const std::string obj =
      "# a tetrahedron\nmtllib x.mtl\nv 0 0 0\nv 1 0 0 0.5 0.5 0.5\nvn 0 0 1\nv 0 1 0\nvt 0 0\n"
      "v 0 0 1\nf 1 2 3\nf 1/1 2/1 4/1\n";
  CloudFileInfo info;
  auto c = ParsePointCloud(obj, CloudFormat::kAuto, "t.obj", &info);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(info.format, CloudFormat::kObj);
  EXPECT_EQ(c->xyz, kTetra);
  EXPECT_THAT(Msg(ParsePointCloud("v 0 0\n", CloudFormat::kObj, "bad.obj").status()),
              HasSubstr("bad.obj: line 1: expected x y z, found 2 values"));
  EXPECT_THAT(Msg(ParsePointCloud("f 1 2 3\n", CloudFormat::kObj, "bad.obj").status()),
              HasSubstr("no vertex"));
}

TEST(formats_MeshRead, OffWithCommentsAndOneLineHeader) {
  for (const std::string& off : {std::string("OFF\n# made by hand\n4 2 0\n0 0 0\n1 0 0\n\n0 1 0\n0 0 1\n"
                                            "3 0 1 2\n3 0 1 3\n"),
                                std::string("OFF 4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1 255 0 0\n")}) {
    CloudFileInfo info;
    auto c = ParsePointCloud(off, CloudFormat::kAuto, "t.dat", &info);  // by content
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(info.format, CloudFormat::kOff);
    EXPECT_EQ(c->xyz, kTetra);
  }
  EXPECT_THAT(Msg(ParsePointCloud("OFF\n5 0 0\n0 0 0\n", CloudFormat::kOff, "bad.off").status()),
              HasSubstr("bad.off: OFF data truncated: header announces 5 vertices"));
  EXPECT_EQ(ParsePointCloud("OFF\n5 0 0\n", CloudFormat::kOff, "big.off", nullptr, 4).status().code(),
            absl::StatusCode::kOutOfRange);
}

std::string BinaryStl(const std::vector<std::array<int, 3>>& faces) {
  std::string out(80, ' ');
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(faces.size()));
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) Put<float>(&out, 0);  // normal
    for (int k : f) {
      for (int a = 0; a < 3; ++a) Put<float>(&out, kTetra[3 * k + a]);
    }
    Put<std::uint16_t>(&out, 0);
  }
  return out;
}

TEST(formats_MeshRead, StlVerticesOnceEach) {
  const std::vector<std::array<int, 3>> faces = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  CloudFileInfo info;
  auto c = ParsePointCloud(BinaryStl(faces), CloudFormat::kAuto, "t.bin", &info);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(info.format, CloudFormat::kStl);
  EXPECT_EQ(c->xyz, kTetra);  // 12 corners, 4 vertices
  std::string ascii = "solid t\n";
  for (const auto& f : faces) {
    ascii += " facet normal 0 0 0\n  outer loop\n";
    for (int k : f) {
      ascii += "   vertex " + std::to_string(kTetra[3 * k]) + " " + std::to_string(kTetra[3 * k + 1]) +
               " " + std::to_string(kTetra[3 * k + 2]) + "\n";
    }
    ascii += "  endloop\n endfacet\n";
  }
  ascii += "endsolid t\n";
  c = ParsePointCloud(ascii, CloudFormat::kAuto, "t.stl", &info);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(info.variant, "ascii STL vertices");
  EXPECT_EQ(c->xyz, kTetra);
  std::string cut = BinaryStl(faces);
  cut.pop_back();
  EXPECT_THAT(Msg(ParsePointCloud(cut, CloudFormat::kStl, "cut.stl").status()),
              HasSubstr("cut.stl: binary STL truncated"));
  EXPECT_FALSE(SerializePointCloud({kTetra.data(), 4}, CloudFormat::kStl).ok());
}

}  // namespace
}  // namespace ogskel::io
