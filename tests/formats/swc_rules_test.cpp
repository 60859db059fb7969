// The SWC writer against the rules NeuroM, MorphIO and navis read SWC by,
// checked on the file's text (not through ogskel's own reader): positive
// types, ids 1..n ascending, every parent before its child, one root per
// component, the node's radius in the radius column. On the synthetic
// shapes, and on the real meshes of ../shared/data when present.
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "ogskel/synthetic/shapes.h"

namespace ogskel::io {
namespace {

namespace fs = std::filesystem;

void ExpectValidSwc(const Skeleton& sk, const std::string& what) {
  SCOPED_TRACE(what);
  absl::StatusOr<std::string> text = SerializeSkeleton(sk, SkeletonFormat::kSwc);
  ASSERT_TRUE(text.ok()) << text.status();
  std::istringstream in(*text);
  std::string line;
  std::vector<std::int64_t> node_index;
  std::int64_t expected_id = 1, roots = 0;
  std::vector<double> radius;
  while (std::getline(in, line)) {
    if (line.rfind("# node-index", 0) == 0) {
      std::istringstream w(line.substr(12));
      for (std::int64_t i; w >> i;) node_index.push_back(i);
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream w(line);
    std::int64_t id = 0, type = 0, parent = 0;
    double x, y, z, r;
    ASSERT_TRUE(w >> id >> type >> x >> y >> z >> r >> parent) << line;
    EXPECT_EQ(id, expected_id++) << "ids must be 1..n, ascending: " << line;
    EXPECT_GT(type, 0) << "MorphIO refuses type <= 0: " << line;
    EXPECT_NE(type, 1) << "a soma per root would be several somata: " << line;
    if (parent == -1) {
      ++roots;
    } else {
      EXPECT_GE(parent, 1) << line;
      EXPECT_LT(parent, id) << "a parent must come before its child: " << line;
    }
    radius.push_back(r);
  }
  ASSERT_EQ(static_cast<std::size_t>(expected_id - 1), sk.nodes.size());
  EXPECT_EQ(static_cast<std::uint64_t>(roots), ComputeTopology(sk).components)
      << "one root per component";
  ASSERT_EQ(node_index.size(), sk.nodes.size());
  for (std::size_t k = 0; k < node_index.size(); ++k) {
    EXPECT_EQ(radius[k], sk.nodes[static_cast<std::size_t>(node_index[k])].radius) << "id " << k + 1;
  }
  // And ogskel's own reader gets the whole graph back, in node order.
  absl::StatusOr<Skeleton> back = ParseSkeleton(*text, SkeletonFormat::kSwc, "s.swc");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->edges, sk.edges);
  for (std::size_t i = 0; i < sk.nodes.size(); ++i) {
    EXPECT_EQ(back->nodes[i].position, sk.nodes[i].position) << i;
  }
}

TEST(formats_SwcRules, SyntheticShapes) {
  for (const char* name : {"tube", "ring", "y", "genus2", "tree"}) {
    synthetic::ScanOptions scan;
    scan.points = 30000;
    scan.noise = 0.02;
    scan.outliers = 0.005;
    const synthetic::Scan s = synthetic::GenerateScan(*synthetic::ParseShape(name), scan);
    for (bool raw : {false, true}) {
      SkeletonizeOptions options;
      options.raw = raw;
      absl::StatusOr<Skeleton> sk = skeletonize({s.xyz.data(), s.xyz.size() / 3}, options);
      ASSERT_TRUE(sk.ok()) << sk.status();
      ExpectValidSwc(*sk, std::string(name) + (raw ? " raw" : ""));
    }
  }
}

TEST(formats_SwcRules, RealMeshes) {
  const fs::path data = OGSKEL_SHARED_DATA;
  int checked = 0;
  for (const char* file : {"cgal_cheese.ply", "cgal_man.ply", "cgal_armadillo.ply",
                           "cgal_refined_elephant.ply"}) {
    if (!fs::exists(data / file)) continue;
    absl::StatusOr<PointCloud> cloud = ReadPointCloud((data / file).string());
    ASSERT_TRUE(cloud.ok()) << cloud.status();
    absl::StatusOr<Skeleton> sk = skeletonize(cloud->view());
    ASSERT_TRUE(sk.ok()) << sk.status();
    ExpectValidSwc(*sk, file);
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "no meshes in " << data;
}

}  // namespace
}  // namespace ogskel::io
