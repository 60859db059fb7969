// End-to-end tests: run the built `ogskel` binary as a subprocess.
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_fixture.h"
#include "commands.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "support/run_cli.h"

namespace ogskel::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

using Result = testing_support::CliResult;
using testing_support::Slurp;

TEST_F(Cli, HelpAndVersion) {
  Result r = Run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("skeletonize"));
  EXPECT_THAT(r.out, HasSubstr("generate"));
  r = Run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, StartsWith("ogskel "));
  for (const char* cmd : {"skeletonize", "render", "info", "generate"}) {
    r = Run(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_THAT(r.out, StartsWith("Usage: ogskel " + std::string(cmd))) << cmd;
    Result h = Run(std::string("help ") + cmd);
    EXPECT_EQ(h.code, 0);
    EXPECT_EQ(h.out, r.out);
    Result s = Run(std::string(cmd) + " -h");
    EXPECT_EQ(s.out, r.out);
  }
}

TEST_F(Cli, UsageErrorsExitTwo) {
  Result r = Run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("Usage"));
  r = Run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "ogskel: unknown command 'frobnicate'\nTry 'ogskel --help'.\n");
  r = Run("skeletonize a.ply --bogus");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "ogskel: unknown option '--bogus'\nTry 'ogskel skeletonize --help'.\n");
  r = Run("skeletonize a.ply --k");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("'--k' needs a value"));
  r = Run("skeletonize a.ply --k=abc");
  EXPECT_EQ(r.code, 2);
  r = Run("skeletonize");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing INPUT"));
  r = Run("skeletonize a.ply b.ply");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("several inputs need -o DIR"));
  r = Run("skeletonize a.ply b.ply -o out --labels l.txt");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--labels"));
  r = Run("skeletonize a.ply --format yaml");
  EXPECT_EQ(r.code, 2);
  r = Run("skeletonize a.ply -o a.weird");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--format"));
  r = Run("generate blob -o x.ply");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("blob"));
  EXPECT_THAT(r.err, HasSubstr("Try 'ogskel generate --help'."));
  r = Run("generate tube");
  EXPECT_EQ(r.code, 2);
  r = Run("generate tube -o x.ply --points -5");
  EXPECT_EQ(r.code, 2);
  r = Run("generate tube -o x.ply --one-sided=yes");
  EXPECT_EQ(r.code, 2);
  r = Run("render a.ply -o a.jpg");
  EXPECT_EQ(r.code, 2);
  r = Run("render a.ply -o a.png --views front,back");
  EXPECT_EQ(r.code, 2);
  r = Run("info");
  EXPECT_EQ(r.code, 2);
  r = Run("help nosuch");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "x.ply"));
}

TEST_F(Cli, BadInputFailsWithOneAndNamesTheFile) {
  Result r = Run("skeletonize missing.ply");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, StartsWith("ogskel: "));
  EXPECT_THAT(r.err, HasSubstr("missing.ply"));
  {
    std::ofstream f(dir_ / "broken.ply", std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
         "property float y\nproperty float z\nend_header\n"
      << std::string(100, '\0');
  }
  for (const char* cmd : {"skeletonize broken.ply", "info broken.ply", "render broken.ply -o b.png"}) {
    r = Run(cmd);
    EXPECT_EQ(r.code, 1) << cmd;
    EXPECT_THAT(r.err, HasSubstr("broken.ply")) << cmd;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "b.png"));
}

// PNG signature and the IHDR size.
void ExpectPng(const fs::path& p, int width) {
  const std::string png = Slurp(p);
  ASSERT_GT(png.size(), 33u) << p;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  auto u32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(png[at])) << 24) | (std::uint32_t(std::uint8_t(png[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(png[at + 2])) << 8) | std::uint32_t(std::uint8_t(png[at + 3]));
  };
  EXPECT_EQ(u32(16), std::uint32_t(width));
  EXPECT_GT(u32(20), 100u);
}

TEST_F(Cli, GenerateSkeletonizeRenderPipeline) {
  Result r = Run("generate tree -o tree.ply --points 6000 --noise 0.01 --one-sided --seed 7 "
                 "--truth truth.json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto cloud = io::ReadPointCloud((dir_ / "tree.ply").string());
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->size(), 6000u);
  auto truth = io::ReadSkeleton((dir_ / "truth.json").string());
  ASSERT_TRUE(truth.ok()) << truth.status();
  const SkeletonTopology tt = ComputeTopology(*truth);
  EXPECT_EQ(tt.components, 1u);
  EXPECT_EQ(tt.cycles, 0u);
  EXPECT_GE(tt.endpoints, 5u);

  r = Run("skeletonize tree.ply");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("tree.ply: 6000 points"));
  EXPECT_THAT(r.err, HasSubstr("nodes"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);  // no progress bar: not a tty
  auto sk = io::ReadSkeleton((dir_ / "tree.skeleton.json").string());
  ASSERT_TRUE(sk.ok()) << sk.status();
  EXPECT_GE(sk->nodes.size(), 1u);

  r = Run("render tree.ply tree.skeleton.json -o tree.png");
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectPng(dir_ / "tree.png", 1800);
  r = Run("render tree.ply -o points.png --size 600 --views top,front");
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectPng(dir_ / "points.png", 600);
  r = Run("render tree.ply truth.json -o truth.png --size=900");
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectPng(dir_ / "truth.png", 900);

  r = Run("info tree.ply");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("points:    6000"));
  EXPECT_THAT(r.out, HasSubstr("ply"));
  EXPECT_THAT(r.out, HasSubstr("centroid:"));
}

TEST_F(Cli, SkeletonizeOutputsFormatsAndLabels) {
  ASSERT_EQ(Run("generate ring -o ring.xyz --points 3000 --quiet").code, 0);
  Result r = Run("skeletonize ring.xyz -o ring.obj --k 40 --raw --labels ring.labels --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(io::ReadSkeleton((dir_ / "ring.obj").string()).ok());
  const std::string labels = Slurp(dir_ / "ring.labels");
  EXPECT_EQ(std::count(labels.begin(), labels.end(), '\n'), 3000);
  r = Run("skeletonize ring.xyz --format swc --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "ring.skeleton.swc"));
  r = Run("skeletonize ring.xyz -o ring_out.ply --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(io::ReadSkeleton((dir_ / "ring_out.ply").string()).ok());
}

TEST_F(Cli, BatchModeWritesIntoADirectory) {
  ASSERT_EQ(Run("generate tube -o a.ply --points 2000 --quiet").code, 0);
  ASSERT_EQ(Run("generate y -o b.xyz --points 2000 --quiet").code, 0);
  Result r = Run("skeletonize a.ply b.xyz -o out/skel");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2);
  EXPECT_TRUE(io::ReadSkeleton((dir_ / "out/skel/a.skeleton.json").string()).ok());
  EXPECT_TRUE(io::ReadSkeleton((dir_ / "out/skel/b.skeleton.json").string()).ok());
  r = Run("skeletonize a.ply b.xyz -o out/skel --format ply --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out/skel/a.skeleton.ply"));
  EXPECT_TRUE(fs::exists(dir_ / "out/skel/b.skeleton.ply"));
  // One bad file: the others are still written, the exit code is 1.
  r = Run("skeletonize a.ply nope.ply b.xyz -o out2 --quiet");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("nope.ply"));
  EXPECT_TRUE(fs::exists(dir_ / "out2/a.skeleton.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out2/b.skeleton.json"));
  // -o naming an existing file with several inputs is a usage error.
  r = Run("skeletonize a.ply b.xyz -o a.ply");
  EXPECT_EQ(r.code, 2);
  // A single input with -o DIR/ goes into the directory.
  r = Run("skeletonize a.ply -o single/ --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "single/a.skeleton.json"));
}

TEST(TruthToSkeleton, MergesSharedVerticesAndClosesCycles) {
  synthetic::ScanOptions o;
  o.points = 10;
  const Skeleton ring = TruthToSkeleton(synthetic::GenerateScan(synthetic::Shape::kRing, o).truth);
  EXPECT_EQ(ComputeTopology(ring).cycles, 1u);
  EXPECT_EQ(ring.nodes.size(), ring.edges.size());
  for (auto shape : {synthetic::Shape::kTube, synthetic::Shape::kY, synthetic::Shape::kGenus2,
                     synthetic::Shape::kTree}) {
    const synthetic::GroundTruth t = synthetic::GenerateScan(shape, o).truth;
    const SkeletonTopology topo = ComputeTopology(TruthToSkeleton(t));
    EXPECT_EQ(topo.components, 1u) << synthetic::ShapeName(shape);
    EXPECT_EQ(topo.cycles, std::uint64_t(t.cycles)) << synthetic::ShapeName(shape);
    EXPECT_EQ(topo.endpoints, std::uint64_t(t.endpoints)) << synthetic::ShapeName(shape);
    EXPECT_EQ(topo.junctions, std::uint64_t(t.junctions)) << synthetic::ShapeName(shape);
  }
}

}  // namespace
}  // namespace ogskel::cli
