#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/skeleton_io.h"
#include "test_util.h"

namespace ogskel::io {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::Msg;

constexpr auto kInvalid = absl::StatusCode::kInvalidArgument;

// A skeleton with two components, one of them holding two independent cycles.
Skeleton MakeSkeleton() {
  Skeleton sk;
  const double pos[][3] = {{0, 0, 0},         {1.0 / 3, 0.1, -0.2}, {2, 1e-17, 3e20}, {3.5, -4.25, 1},
                           {0.1, 0.2, 0.3},   {-1, -2, -3},         {10, 20, 30},     {11, 21, 31}};
  for (std::size_t i = 0; i < std::size(pos); ++i) {
    SkeletonNode n;
    n.position = {pos[i][0], pos[i][1], pos[i][2]};
    n.weight = static_cast<double>(10 + i);
    n.radius = 0.1 * static_cast<double>(i) + 1.0 / 7;
    sk.nodes.push_back(n);
  }
  // 0-1-2-3-0 cycle, 1-4-5-1 cycle, component {6,7}.
  sk.edges = {{0, 1}, {0, 3}, {1, 2}, {1, 4}, {1, 5}, {2, 3}, {4, 5}, {6, 7}};
  sk.stats.points = 123456789012ull;
  sk.stats.stray_points = 77;
  sk.stats.max_points_per_leaf = 351;
  sk.stats.octree_depth = 9;
  sk.stats.leaves = 1000;
  sk.stats.graph_vertices = 1000;
  sk.stats.graph_edges = 2500;
  sk.stats.candidate_edges = 3000;
  sk.stats.reduced_vertices = 8;
  sk.stats.reduced_edges = 8;
  sk.stats.e_merges = 700;
  sk.stats.v_merges = 292;
  sk.stats.skeleton_nodes = 8;
  sk.stats.skeleton_edges = 8;
  sk.stats.components = 2;
  sk.stats.cycles = 2;
  sk.stats.seconds_validate = 0.001;
  sk.stats.seconds_octree = 0.1234567890123;
  sk.stats.seconds_graph = 1.0 / 3;
  sk.stats.seconds_reduce = 2e-9;
  sk.stats.seconds_refine = 0.5;
  sk.stats.seconds_total = 1.2;
  return sk;
}

void ExpectSameGraph(const Skeleton& a, const Skeleton& b, bool weight, bool radius) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].position, b.nodes[i].position) << "node " << i;
    if (weight) {
      EXPECT_EQ(a.nodes[i].weight, b.nodes[i].weight) << "node " << i;
    }
    if (radius) {
      EXPECT_EQ(a.nodes[i].radius, b.nodes[i].radius) << "node " << i;
    }
  }
  EXPECT_EQ(a.edges, b.edges);
}

// The counts; timings are not in the files.
void ExpectSameStats(const SkeletonStats& a, const SkeletonStats& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.stray_points, b.stray_points);
  EXPECT_EQ(a.max_points_per_leaf, b.max_points_per_leaf);
  EXPECT_EQ(a.octree_depth, b.octree_depth);
  EXPECT_EQ(a.leaves, b.leaves);
  EXPECT_EQ(a.graph_vertices, b.graph_vertices);
  EXPECT_EQ(a.graph_edges, b.graph_edges);
  EXPECT_EQ(a.candidate_edges, b.candidate_edges);
  EXPECT_EQ(a.reduced_vertices, b.reduced_vertices);
  EXPECT_EQ(a.reduced_edges, b.reduced_edges);
  EXPECT_EQ(a.e_merges, b.e_merges);
  EXPECT_EQ(a.v_merges, b.v_merges);
  EXPECT_EQ(a.skeleton_nodes, b.skeleton_nodes);
  EXPECT_EQ(a.skeleton_edges, b.skeleton_edges);
  EXPECT_EQ(a.components, b.components);
  EXPECT_EQ(a.cycles, b.cycles);
}

TEST(formats_SkeletonJson, RoundTripIsExact) {
  Skeleton sk = MakeSkeleton();
  auto text = SerializeSkeleton(sk, SkeletonFormat::kJson);
  ASSERT_TRUE(text.ok()) << text.status();
  auto back = ParseSkeleton(*text, SkeletonFormat::kJson, "s.json");
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameGraph(sk, *back, true, true);
  ExpectSameStats(sk.stats, back->stats);
}

TEST(formats_SkeletonJson, SchemaKeysPresent) {
  Skeleton sk = MakeSkeleton();
  std::string text = *SerializeSkeleton(sk, SkeletonFormat::kJson);
  for (const char* key :
       {"\"format\": \"ogskel-skeleton\"", "\"version\": 1", "\"nodes\": [", "\"edges\": [",
        "\"stats\": {", "{\"id\": 0, \"position\": [0, 0, 0], \"weight\": 10, \"radius\": ", "[6, 7]",
        "\"points\": 123456789012", "\"max_points_per_leaf\": 351", "\"octree_depth\": 9",
        "\"leaves\": 1000", "\"graph_vertices\": 1000", "\"graph_edges\": 2500",
        "\"candidate_edges\": 3000", "\"reduced_vertices\": 8", "\"reduced_edges\": 8",
        "\"e_merges\": 700", "\"v_merges\": 292", "\"skeleton_nodes\": 8", "\"skeleton_edges\": 8",
        "\"components\": 2", "\"cycles\": 2", "\"stray_points\": 77"}) {
    EXPECT_THAT(text, HasSubstr(key));
  }
  // Timings would make the same skeleton a different file each run.
  EXPECT_THAT(text, Not(HasSubstr("seconds")));
}

TEST(formats_SkeletonJson, OldFilesWithTimingsStillRead) {
  auto r = ParseSkeleton(
      R"({"format": "ogskel-skeleton", "version": 1, "nodes": [], "edges": [],
          "stats": {"points": 5, "seconds_total": 1.5}})",
      SkeletonFormat::kJson, "old.json");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->stats.points, 5u);
  EXPECT_EQ(r->stats.seconds_total, 1.5);
}

TEST(formats_SkeletonJson, EmptySkeletonAndNonFinite) {
  Skeleton empty;
  auto text = SerializeSkeleton(empty, SkeletonFormat::kJson);
  ASSERT_TRUE(text.ok());
  auto back = ParseSkeleton(*text, SkeletonFormat::kJson, "e.json");
  ASSERT_TRUE(back.ok()) << back.status() << "\n" << *text;
  EXPECT_TRUE(back->nodes.empty());

  Skeleton sk;
  sk.nodes.resize(1);
  sk.nodes[0].radius = std::numeric_limits<double>::quiet_NaN();
  text = SerializeSkeleton(sk, SkeletonFormat::kJson);
  EXPECT_THAT(*text, HasSubstr("\"radius\": null"));
  back = ParseSkeleton(*text, SkeletonFormat::kJson, "n.json");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(std::isnan(back->nodes[0].radius));
}

TEST(formats_SkeletonJson, Malformed) {
  const std::string good = *SerializeSkeleton(MakeSkeleton(), SkeletonFormat::kJson);
  struct Case {
    std::string text;
    absl::StatusCode code;
    std::string substr;
  };
  std::vector<Case> cases = {
      {"", kInvalid, "invalid JSON"},
      {"[]", kInvalid, "must be an object"},
      {"{\"format\": \"other\"}", kInvalid, "ogskel-skeleton"},
      {"{\"format\": \"ogskel-skeleton\", \"version\": 2, \"nodes\": [], \"edges\": []}",
       absl::StatusCode::kUnimplemented, "version 2"},
      {"{\"format\": \"ogskel-skeleton\", \"version\": 1, \"nodes\": [], \"edges\": [],}", kInvalid,
       "invalid JSON"},
      {"{\"format\": \"ogskel-skeleton\", \"version\": 1, \"nodes\": [{\"position\": [1, 2]}], "
       "\"edges\": []}",
       kInvalid, "node 0"},
      {"{\"format\": \"ogskel-skeleton\", \"version\": 1, \"nodes\": [{\"position\": [1, 2, 3]}], "
       "\"edges\": [[0, 1]]}",
       kInvalid, "edge 0"},
      {"{\"format\": \"ogskel-skeleton\", \"version\": 1, \"nodes\": [{\"position\": [1, 2, 3]}], "
       "\"edges\": [[0, 0]]}",
       kInvalid, "to itself"},
      {"{\"format\": \"ogskel-skeleton\", \"version\": 1, \"nodes\": [{\"id\": 5, \"position\": [1, 2, 3]}], "
       "\"edges\": []}",
       kInvalid, "\"id\""},
      {"{\"format\": \"ogskel-skeleton\", \"version\": 1, \"nodes\": [], \"edges\": [], \"stats\": "
       "{\"points\": -1}}",
       kInvalid, "stats.points"},
      {"{\"format\": \"ogskel-skeleton\", \"format\": \"ogskel-skeleton\"}", kInvalid, "duplicate key"},
      {"{\"a\": 01}", kInvalid, "line 1, column 8: syntax error while parsing object - unexpected number literal"},
      {"{\"a\": NaN}", kInvalid, "invalid literal"},
      {"{\"a\": \"\x01\"}", kInvalid, "control character"},
      {std::string(100, '[') + std::string(100, ']'), kInvalid, "nesting"},
      {good + "x", kInvalid, "expected end of input"},
      {good.substr(0, good.size() / 2), kInvalid, "invalid JSON"},
  };
  for (const Case& c : cases) {
    auto r = ParseSkeleton(c.text, SkeletonFormat::kJson, "bad.json");
    EXPECT_EQ(r.status().code(), c.code) << c.text.substr(0, 80) << " -> " << r.status();
    EXPECT_THAT(Msg(r.status()), HasSubstr("bad.json: ")) << c.text.substr(0, 80);
    EXPECT_THAT(Msg(r.status()), HasSubstr(c.substr)) << c.text.substr(0, 80) << " -> " << r.status();
  }
}

TEST(formats_SkeletonJson, EscapesAndUnicodeInIgnoredKeys) {
  std::string text =
      "{\"format\": \"ogskel-skeleton\", \"version\": 1, \"note\": \"a\\u00e9\\ud83d\\ude00\\n\\\"\", "
      "\"nodes\": [{\"position\": [1e2, -0.5E-1, 0]}], \"edges\": []}";
  auto r = ParseSkeleton(text, SkeletonFormat::kAuto, "x");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->nodes[0].position, (std::array<double, 3>{100, -0.05, 0}));
  EXPECT_FALSE(ParseSkeleton("{\"a\": \"\\ud83d\"}", SkeletonFormat::kJson, "x").ok());
}

TEST(formats_SkeletonPly, RoundTrip) {
  Skeleton sk = MakeSkeleton();
  auto text = SerializeSkeleton(sk, SkeletonFormat::kPly);
  ASSERT_TRUE(text.ok());
  EXPECT_THAT(*text, HasSubstr("element edge 8\nproperty int vertex1\nproperty int vertex2\n"));
  auto back = ParseSkeleton(*text, SkeletonFormat::kAuto, "s.ply");
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameGraph(sk, *back, true, true);
}

TEST(formats_SkeletonPly, BinaryEdgesFirstAndMalformed) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement edge 1\nproperty uint vertex1\nproperty uint "
      "vertex2\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  testing::Put<std::uint32_t>(&bytes, 1);
  testing::Put<std::uint32_t>(&bytes, 0);
  for (float v : {1.f, 2.f, 3.f, 4.f, 5.f, 6.f}) testing::Put<float>(&bytes, v);
  auto r = ParseSkeleton(bytes, SkeletonFormat::kPly, "b.ply");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->nodes.size(), 2u);
  EXPECT_EQ(r->edges, (std::vector<std::array<std::uint32_t, 2>>{{0, 1}}));
  EXPECT_EQ(r->nodes[1].position, (std::array<double, 3>{4, 5, 6}));

  std::string bad = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
                    "y\nproperty float z\nelement edge 1\nproperty int vertex1\nproperty int "
                    "vertex2\nend_header\n1 2 3\n0 7\n";
  EXPECT_ERROR(ParseSkeleton(bad, SkeletonFormat::kPly, "bad.ply"), kInvalid, "bad.ply: edge 0");
  EXPECT_ERROR(ParseSkeleton(bad.substr(0, bad.size() - 4), SkeletonFormat::kPly, "bad.ply"), kInvalid,
               "bad.ply: edge data truncated");
}

TEST(formats_SkeletonObj, RoundTrip) {
  Skeleton sk = MakeSkeleton();
  auto text = SerializeSkeleton(sk, SkeletonFormat::kObj);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text->rfind("# ogskel skeleton", 0), 0u);
  EXPECT_THAT(*text, HasSubstr("\nl 7 8\n"));
  auto back = ParseSkeleton(*text, SkeletonFormat::kAuto, "s.obj");
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameGraph(sk, *back, false, false);
}

TEST(formats_SkeletonObj, PolylinesRelativeIndicesAndErrors) {
  auto r = ParseSkeleton("o thing\nv 0 0 0\nv 1 0 0\nv 2 0 0 1.0\nvn 0 0 1\nl 1/1 2 -1\nf 1 2 3\n",
                         SkeletonFormat::kObj, "p.obj");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->edges, (std::vector<std::array<std::uint32_t, 2>>{{0, 1}, {1, 2}}));
  EXPECT_ERROR(ParseSkeleton("v 0 0 0\nv 1 0 0\nl 1 3\n", SkeletonFormat::kObj, "bad.obj"), kInvalid,
               "bad.obj: line segment 0 names vertex 3");
  EXPECT_ERROR(ParseSkeleton("v 0 zero 0\n", SkeletonFormat::kObj, "bad.obj"), kInvalid,
               "bad.obj: line 1: not a number");
  EXPECT_ERROR(ParseSkeleton("v 0 0 0\nl 1 x\n", SkeletonFormat::kObj, "bad.obj"), kInvalid,
               "bad.obj: line 2: bad vertex index");
}

TEST(formats_SkeletonSwc, RoundTripRestoresCycleEdgesFromComments) {
  Skeleton sk = MakeSkeleton();
  auto text = SerializeSkeleton(sk, SkeletonFormat::kSwc);
  ASSERT_TRUE(text.ok());
  // 8 nodes, 2 components: a forest of 6 edges, 2 closing cycles.
  // BFS from node 0: ids 1..6 are nodes 0 1 3 2 4 5, then 6 7; the edges
  // 2-3 and 4-5 close the cycles.
  EXPECT_THAT(*text, HasSubstr("# node-index 0 1 3 2 4 5 6 7\n"));
  EXPECT_THAT(*text, HasSubstr("# cycle-edge 3 4\n"));
  EXPECT_THAT(*text, HasSubstr("# cycle-edge 5 6\n"));
  int node_lines = 0, roots = 0;
  std::istringstream in(*text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    ++node_lines;
    if (line.size() >= 3 && line.substr(line.size() - 3) == " -1") ++roots;
  }
  EXPECT_EQ(node_lines, 8);
  EXPECT_EQ(roots, 2);
  auto back = ParseSkeleton(*text, SkeletonFormat::kAuto, "s.swc");
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameGraph(sk, *back, false, true);

  // Without the comments only the spanning forest is left.
  std::string stripped;
  std::istringstream in2(*text);
  while (std::getline(in2, line)) {
    if (line.rfind("# cycle-edge", 0) != 0) stripped += line + "\n";
  }
  auto forest = ParseSkeleton(stripped, SkeletonFormat::kSwc, "f.swc");
  ASSERT_TRUE(forest.ok());
  EXPECT_EQ(forest->edges.size(), 6u);
}

TEST(formats_SkeletonSwc, ForeignIdsAndErrors) {
  auto r = ParseSkeleton("# neuron\n10 1 0 0 0 1 -1\n20 3 1 0 0 0.5 10\n30 3 2 0 0 0.5 20\n",
                         SkeletonFormat::kSwc, "n.swc");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->nodes.size(), 3u);
  EXPECT_EQ(r->edges, (std::vector<std::array<std::uint32_t, 2>>{{0, 1}, {1, 2}}));
  EXPECT_EQ(r->nodes[2].position[0], 2);
  EXPECT_ERROR(ParseSkeleton("1 0 0 0 0 1 -1\n2 0 0 0 0 1 5\n", SkeletonFormat::kSwc, "bad.swc"), kInvalid,
               "bad.swc: SWC node 2 has parent 5");
  EXPECT_ERROR(ParseSkeleton("1 0 0 0 0 1 -1\n1 0 0 0 0 1 -1\n", SkeletonFormat::kSwc, "bad.swc"), kInvalid,
               "bad.swc: duplicate SWC id 1");
  EXPECT_ERROR(ParseSkeleton("1 0 0 0 0 1\n", SkeletonFormat::kSwc, "bad.swc"), kInvalid,
               "bad.swc: line 1: expected");
  EXPECT_ERROR(ParseSkeleton("1 0 0 x 0 1 -1\n", SkeletonFormat::kSwc, "bad.swc"), kInvalid,
               "bad.swc: line 1: not a number");
  EXPECT_ERROR(ParseSkeleton("1 0 0 0 0 1 -1\n# cycle-edge 1 9\n", SkeletonFormat::kSwc, "bad.swc"),
               kInvalid, "bad.swc: cycle-edge 1 9");
}

TEST(formats_SkeletonIo, FilesFormatsAndLabels) {
  Skeleton sk = MakeSkeleton();
  for (const char* ext : {"json", "ply", "obj", "swc"}) {
    std::string path = testing::TempPath(std::string("s.") + ext);
    ASSERT_TRUE(WriteSkeleton(path, sk).ok()) << ext;
    auto back = ReadSkeleton(path);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->edges, sk.edges) << ext;
    EXPECT_EQ(SkeletonFormatName(*SkeletonFormatFromPath(path)), ext);
    EXPECT_EQ(*ParseSkeletonFormat(ext), *SkeletonFormatFromPath(path));
  }
  EXPECT_FALSE(SkeletonFormatFromPath("x.txt").ok());
  EXPECT_FALSE(ParseSkeletonFormat("yaml").ok());
  EXPECT_EQ(ReadSkeleton("/nonexistent/s.json").status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(Msg(ReadSkeleton("/nonexistent/s.json").status()), HasSubstr("/nonexistent/s.json"));

  sk.point_labels = {0, 3, Skeleton::kNoNode, 7};
  std::string path = testing::TempPath("labels.txt");
  ASSERT_TRUE(WritePointLabels(path, sk).ok());
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "0\n3\n-1\n7\n");
}

TEST(formats_SkeletonIo, SerializeNormalizesOrRejectsEdges) {
  Skeleton sk;
  sk.nodes.resize(3);
  sk.edges = {{2, 1}, {1, 0}, {0, 1}};
  auto back = ParseSkeleton(*SerializeSkeleton(sk, SkeletonFormat::kJson), SkeletonFormat::kJson, "n");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->edges, (std::vector<std::array<std::uint32_t, 2>>{{0, 1}, {1, 2}}));
  sk.edges = {{0, 5}};
  EXPECT_EQ(SerializeSkeleton(sk, SkeletonFormat::kSwc).status().code(), kInvalid);
}

}  // namespace
}  // namespace ogskel::io
