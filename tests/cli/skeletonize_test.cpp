// `ogskel skeletonize` end to end: safe outputs, limits, every option as a
// flag, georeferenced clouds, determinism and the batch conveniences.
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_fixture.h"
#include "georef_cloud.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "ogskel/options/option_table.h"
#include "ogskel/synthetic/shapes.h"
#ifdef OGSKEL_WITH_SERVICE
#include "common.h"
#include "ogskel/server/server.h"
#endif

namespace ogskel::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using Result = testing_support::CliResult;

int FilesIn(const fs::path& dir) {
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST_F(Cli, AnOutputThatIsTheInputIsRefused) {
  ASSERT_EQ(Run("generate tube -o same.ply --points 2000 --quiet").code, 0);
  const std::string before = Read("same.ply");
  fs::create_symlink("same.ply", dir_ / "link.ply");
  for (const char* args : {"skeletonize same.ply -o same.ply --format ply",
                           "skeletonize same.ply --labels same.ply",
                           "skeletonize same.ply --labels-ply ./same.ply",
                           "skeletonize same.ply -o link.ply --format ply",
                           "skeletonize same.ply -o a.json --labels a.json"}) {
    Result r = Run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_THAT(r.err, HasSubstr("ogskel: ")) << args;
    EXPECT_THAT(r.err, ::testing::AnyOf(HasSubstr("refusing to overwrite it"), HasSubstr("both name")))
        << args;
    EXPECT_EQ(Read("same.ply"), before) << args;
  }
  EXPECT_FALSE(fs::exists(dir_ / "a.json"));
}

TEST_F(Cli, AFailedWriteKeepsTheOldFilesAndLeavesNothingPartial) {
  ASSERT_EQ(Run("generate tree -o tree.ply --points 20000 --quiet").code, 0);
  Write("out.json", "old skeleton");
  Write("out.labels", "old labels");
  Write("out.png", "old picture");
  // 1 KiB per file at most: the 20000 labels, the skeleton and the picture
  // are all bigger.
  Result r = Shell("ulimit -f 1; \"$OGSKEL\" skeletonize tree.ply -o out.json --labels out.labels");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("out.json: write error"));
  EXPECT_THAT(r.err, HasSubstr("File too large"));
  EXPECT_EQ(Read("out.json"), "old skeleton");
  EXPECT_EQ(Read("out.labels"), "old labels");
  ASSERT_EQ(Run("skeletonize tree.ply -o fresh.json --quiet").code, 0);
  r = Shell("ulimit -f 1; \"$OGSKEL\" render tree.ply fresh.json -o out.png");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("out.png"));
  EXPECT_EQ(Read("out.png"), "old picture");
  // tree.ply, the three old files, fresh.json and the captured output.
  EXPECT_EQ(FilesIn(dir_), 7) << "a temporary file was left behind";
}

TEST_F(Cli, MaxPointsLimitsLocalRunsFromTheHeader) {
  ASSERT_EQ(Run("generate tube -o tube.ply --points 1000 --quiet").code, 0);
  Result r = Run("skeletonize tube.ply --max-points 999");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("tube.ply: the file holds 1000 points, more than the limit of 999 "
                               "(--max-points)"));
  EXPECT_EQ(Run("skeletonize tube.ply --max-points 1000 --quiet").code, 0);
  // A 4 KB sparse file that claims 179M points: refused from its header by
  // the default limit, without reading the 2 GB it claims.
  {
    std::ofstream f(dir_ / "sparse.ply", std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 179000000\nproperty float x\n"
         "property float y\nproperty float z\nend_header\n";
  }
  fs::resize_file(dir_ / "sparse.ply", 179000000ull * 12 + 200);
  r = Run("skeletonize sparse.ply");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("the file holds 179000000 points, more than the limit of 20000000"));
  EXPECT_FALSE(fs::exists(dir_ / "sparse.skeleton.json"));
  fs::remove(dir_ / "sparse.ply");
  EXPECT_EQ(Run("skeletonize tube.ply --max-points -1").code, 2);
}

#ifdef OGSKEL_WITH_SERVICE
TEST(CliDefaults, MaxPointsIsTheServersDefault) {
  EXPECT_EQ(kDefaultMaxPoints, server::ServerOptions{}.max_points);
}
#endif

TEST_F(Cli, AsciiPlyWithAMissingColumnNamesTheLine) {
  Write("bad.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n1 1\n2 2 2\n");
  Result r = Run("skeletonize bad.ply");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("bad.ply: line 9 (vertex 1): too few values"));
}

TEST_F(Cli, EveryCoreOptionIsAFlagAndValidatedByName) {
  const Result help = Run("skeletonize --help");
  for (const options::OptionInfo& info : options::OptionTable()) {
    const std::string flag = info.cli_custom ? "--labels" : options::FlagName(info);
    EXPECT_THAT(help.out, HasSubstr("  " + flag)) << info.name;
  }
  ASSERT_EQ(Run("generate ring -o ring.ply --points 4000 --quiet").code, 0);
  Result r = Run("skeletonize ring.ply --reeb-slab-width 0.1");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--reeb-slab-width: reeb.slab_width must be in [1, 100], got 0.1"));
  r = Run("skeletonize ring.ply --octree_max_depth=0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--octree-max-depth: octree.max_depth must be 1 .."));
  r = Run("skeletonize ring.ply --spurs-min-reach fast");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--spurs-min-reach: invalid value 'fast' (expected a number)"));
  r = Run("skeletonize ring.ply --kisses-enabled=maybe");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--kisses-enabled: invalid value 'maybe'"));
  EXPECT_EQ(Run("skeletonize ring.ply --k 10 --octree-max-points-per-leaf 10").code, 2);

  // Flags reach the core: the CLI's file equals the in-process run with the
  // same options, and differs from the default run.
  const std::string flags =
      "--reeb-slab-width 4 --kisses-enabled=false --spurs-min-reach 0.5 --embedding-boundary-nodes=false "
      "--neighbors-edge-radius 1.4 --reeb_min_component_fraction 0.1";
  ASSERT_EQ(Run("skeletonize ring.ply -o tuned.json --quiet " + flags).code, 0);
  ASSERT_EQ(Run("skeletonize ring.ply -o default.json --quiet").code, 0);
  EXPECT_NE(Read("tuned.json"), Read("default.json"));
  SkeletonizeOptions o;
  o.reeb.slab_width = 4;
  o.kisses.enabled = false;
  o.spurs.min_reach = 0.5;
  o.embedding.boundary_nodes = false;
  o.neighbors.edge_radius = 1.4;
  o.reeb.min_component_fraction = 0.1;
  auto cloud = io::ReadPointCloud((dir_ / "ring.ply").string());
  ASSERT_TRUE(cloud.ok());
  auto expected = skeletonize(cloud->view(), o);
  ASSERT_TRUE(expected.ok());
  EXPECT_EQ(Read("tuned.json"), *io::SerializeSkeleton(*expected, io::SkeletonFormat::kJson));
}

TEST_F(Cli, TheSameCloudGivesTheSameFileByteForByte) {
  ASSERT_EQ(Run("generate tree -o tree.ply --points 20000 --quiet").code, 0);
  ASSERT_EQ(Run("skeletonize tree.ply -o a.json --quiet").code, 0);
  Result r = Run("skeletonize tree.ply -o b.json --timings");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(Read("a.json"), Read("b.json"));
  EXPECT_THAT(Read("a.json"), Not(HasSubstr("seconds")));
  EXPECT_THAT(Read("a.json"), HasSubstr("\"stray_points\": "));
  EXPECT_THAT(r.err, HasSubstr("octree "));  // the timings went to stderr
  EXPECT_THAT(r.err, HasSubstr(" total "));
  // Without the huge-page heap (huge_page_heap.h): only the memory differs.
  ASSERT_EQ(Shell("OGSKEL_HUGE_PAGES=0 \"$OGSKEL\" skeletonize tree.ply -o c.json --quiet").code, 0);
  EXPECT_EQ(Read("a.json"), Read("c.json"));
}

TEST_F(Cli, GeoreferencedCloudGivesTheSameSkeletonShifted) {
  Write("at0.xyz", GeorefXyz({0, 0, 0}));
  Write("utm.xyz", GeorefXyz(kUtmShift));
  ASSERT_EQ(Run("skeletonize at0.xyz --quiet --labels at0.labels").code, 0);
  ASSERT_EQ(Run("skeletonize utm.xyz --quiet --labels utm.labels --labels-ply utm.ply").code, 0);
  auto at0 = io::ReadSkeleton((dir_ / "at0.skeleton.json").string());
  auto utm = io::ReadSkeleton((dir_ / "utm.skeleton.json").string());
  ASSERT_TRUE(at0.ok() && utm.ok());
  ASSERT_EQ(utm->nodes.size(), at0->nodes.size());
  EXPECT_EQ(utm->edges, at0->edges);
  EXPECT_EQ(ComputeTopology(*utm).cycles, 0u);
  for (std::size_t i = 0; i < at0->nodes.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(utm->nodes[i].position[a], at0->nodes[i].position[a] + kUtmShift[a]) << i;
    }
    EXPECT_EQ(utm->nodes[i].radius, at0->nodes[i].radius) << i;
  }
  EXPECT_EQ(Read("utm.labels"), Read("at0.labels"));
  // The labelled cloud is in the input's coordinates too.
  auto labelled = io::ReadPointCloud((dir_ / "utm.ply").string());
  ASSERT_TRUE(labelled.ok());
  EXPECT_EQ(labelled->origin, kUtmShift);
  // info shows the file's coordinates; render draws the same picture.
  Result info = Run("info utm.xyz");
  EXPECT_THAT(info.out, HasSubstr("origin:    500000 5400000 300"));
  EXPECT_THAT(info.out, HasSubstr("centroid:  500000."));  // 10 digits: to the 0.1 mm
  EXPECT_THAT(info.out, HasSubstr(" 5400000."));
  fs::create_directories(dir_ / "a");
  fs::create_directories(dir_ / "b");
  fs::copy_file(dir_ / "at0.xyz", dir_ / "a/tree.xyz");
  fs::copy_file(dir_ / "at0.skeleton.json", dir_ / "a/tree.json");
  fs::copy_file(dir_ / "utm.xyz", dir_ / "b/tree.xyz");
  fs::copy_file(dir_ / "utm.skeleton.json", dir_ / "b/tree.json");
  ASSERT_EQ(Run("render a/tree.xyz a/tree.json -o a.png --size 400").code, 0);
  ASSERT_EQ(Run("render b/tree.xyz b/tree.json -o b.png --size 400").code, 0);
  EXPECT_EQ(Read("b.png"), Read("a.png"));
  // The other formats carry the same coordinates, with enough digits.
  for (const char* f : {"ply", "obj", "swc"}) {
    ASSERT_EQ(Run(std::string("skeletonize utm.xyz --quiet --format ") + f).code, 0);
    auto back = io::ReadSkeleton((dir_ / (std::string("utm.skeleton.") + f)).string());
    ASSERT_TRUE(back.ok()) << f;
    for (std::size_t i = 0; i < back->nodes.size(); ++i) {
      EXPECT_EQ(back->nodes[i].position, utm->nodes[i].position) << f << " " << i;
    }
  }
}

TEST_F(Cli, StdinStdoutSkipExistingAndLocalJobs) {
  ASSERT_EQ(Run("generate tube -o a.ply --points 3000 --quiet").code, 0);
  ASSERT_EQ(Run("generate y -o b.ply --points 3000 --quiet").code, 0);
  ASSERT_EQ(Run("generate ring -o c.xyz --points 3000 --quiet").code, 0);
  ASSERT_EQ(Run("skeletonize a.ply -o a.json --quiet").code, 0);
  // - reads standard input and, by default, writes standard output.
  Result r = Shell("\"$OGSKEL\" skeletonize - --quiet < a.ply");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, Read("a.json"));
  r = Shell("cat c.xyz | \"$OGSKEL\" skeletonize - -o - --format obj --quiet --input-format xyz");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("# ogskel skeleton"));
  // --jobs 3 writes what --jobs 1 writes.
  ASSERT_EQ(Run("skeletonize a.ply b.ply c.xyz -o one --quiet").code, 0);
  ASSERT_EQ(Run("skeletonize a.ply b.ply c.xyz -o three --jobs 3 --quiet").code, 0);
  for (const char* f : {"a", "b", "c"}) {
    const std::string name = std::string(f) + ".skeleton.json";
    EXPECT_EQ(Read("three/" + name), Read("one/" + name)) << f;
  }
  // --skip-existing leaves what is there.
  Write("one/b.skeleton.json", "kept");
  fs::remove(dir_ / "one/c.skeleton.json");
  r = Run("skeletonize a.ply b.ply c.xyz -o one --skip-existing");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("b.ply: skipped, one/b.skeleton.json exists"));
  EXPECT_EQ(Read("one/b.skeleton.json"), "kept");
  EXPECT_EQ(Read("one/c.skeleton.json"), Read("three/c.skeleton.json"));
}

}  // namespace
}  // namespace ogskel::cli
