// The skeletonize() entry point: argument checks, degenerate input, stats,
// labels, modes, cancellation, progress and determinism.
#include "ogskel/core/skeletonize.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <future>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/core/reduction.h"
#include "ogskel/synthetic/shapes.h"
#include "test_clouds.h"

namespace ogskel {
namespace {

using ::testing::HasSubstr;
using testing_util::Cloud;
using testing_util::View;

Cloud TubeScan(std::uint64_t points = 20000, std::uint64_t seed = 3,
               synthetic::Shape shape = synthetic::Shape::kTube) {
  synthetic::ScanOptions so;
  so.points = points;
  so.seed = seed;
  return synthetic::GenerateScan(shape, so).xyz;
}

// Checks every node index of the skeleton is in range and edges are a < b,
// sorted and unique. Weights are >= 0: the default pipeline's boundary nodes
// (embedding.h) absorb no point.
void ExpectWellFormed(const Skeleton& s) {
  for (std::size_t i = 0; i < s.edges.size(); ++i) {
    EXPECT_LT(s.edges[i][0], s.edges[i][1]);
    EXPECT_LT(s.edges[i][1], s.nodes.size());
    if (i > 0) {
      EXPECT_LT(s.edges[i - 1], s.edges[i]);
    }
  }
  for (const SkeletonNode& n : s.nodes) {
    for (double v : n.position) EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(n.weight, 0);
    EXPECT_TRUE(std::isfinite(n.weight));
    EXPECT_GE(n.radius, 0);
    EXPECT_TRUE(std::isfinite(n.radius));
  }
}

// ---- Invalid arguments ------------------------------------------------------

TEST(SkeletonizeApi, EmptyCloudIsInvalid) {
  auto r = skeletonize({nullptr, 0});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("empty"));
  const float p[3] = {0, 0, 0};
  EXPECT_EQ(skeletonize({p, 0}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SkeletonizeApi, NullPointerIsInvalid) {
  auto r = skeletonize({nullptr, 10});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("null"));
}

TEST(SkeletonizeApi, NonFiniteNamesFirstBadIndex) {
  Cloud cloud = TubeScan(2000);
  Cloud nan = cloud;
  nan[3 * 1234 + 2] = std::numeric_limits<float>::quiet_NaN();
  nan[3 * 1500] = std::numeric_limits<float>::infinity();
  auto r = skeletonize(View(nan));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("point 1234"));
  EXPECT_THAT(r.status().message(), HasSubstr("NaN"));
  Cloud inf = cloud;
  inf[3 * 7 + 1] = -std::numeric_limits<float>::infinity();
  auto r2 = skeletonize(View(inf));
  EXPECT_EQ(r2.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r2.status().message(), HasSubstr("point 7"));
  EXPECT_THAT(r2.status().message(), HasSubstr("Inf"));
}

struct BadOption {
  std::string name;  // the option's path in SkeletonizeOptions
  SkeletonizeOptions options;
};

std::vector<BadOption> BadOptions() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<BadOption> bad;
  auto add = [&](const std::string& name, auto set) {
    SkeletonizeOptions o;
    set(o);
    bad.push_back({name, o});
  };
  using O = SkeletonizeOptions;
  add("octree.max_points_per_leaf", [](O& o) { o.octree.max_points_per_leaf = (1u << 31) + 1; });
  add("octree.max_points_per_leaf", [](O& o) { o.octree.max_points_per_leaf = 0xffffffffu; });
  add("octree.max_depth", [](O& o) { o.octree.max_depth = 0; });
  add("octree.max_depth", [](O& o) { o.octree.max_depth = 21; });
  add("octree.max_depth", [](O& o) { o.octree.max_depth = -3; });
  add("octree_graph.degenerate_floor", [](O& o) { o.octree_graph.degenerate_floor = -0.01; });
  add("octree_graph.degenerate_floor", [&](O& o) { o.octree_graph.degenerate_floor = nan; });
  add("octree_graph.degenerate_floor", [](O& o) { o.octree_graph.degenerate_floor = 1.5; });
  add("sampling.max_working_points", [](O& o) { o.sampling.max_working_points = 63; });
  add("sampling.max_working_points", [](O& o) { o.sampling.max_working_points = 0; });
  add("sampling.max_working_points", [](O& o) { o.sampling.max_working_points = (1u << 24) + 1; });
  add("sampling.reduced_working_points", [](O& o) { o.sampling.reduced_working_points = 63; });
  add("sampling.reduced_working_points", [](O& o) { o.sampling.reduced_working_points = (1u << 24) + 1; });
  add("neighbors.spacing_neighbors", [](O& o) { o.neighbors.spacing_neighbors = 1; });
  add("neighbors.spacing_neighbors", [](O& o) { o.neighbors.spacing_neighbors = 33; });
  add("neighbors.edge_radius", [](O& o) { o.neighbors.edge_radius = 0.4; });
  add("neighbors.edge_radius", [](O& o) { o.neighbors.edge_radius = 4.5; });
  add("neighbors.edge_radius", [&](O& o) { o.neighbors.edge_radius = nan; });
  add("neighbors.stray_factor", [](O& o) { o.neighbors.stray_factor = 1; });
  add("neighbors.stray_factor", [](O& o) { o.neighbors.stray_factor = -2; });
  add("neighbors.stray_factor", [&](O& o) { o.neighbors.stray_factor = inf; });
  add("neighbors.stray_factor", [&](O& o) { o.neighbors.stray_factor = nan; });
  add("neighbors.local_stray_factor", [](O& o) { o.neighbors.local_stray_factor = 1; });
  add("neighbors.local_stray_factor", [](O& o) { o.neighbors.local_stray_factor = -2; });
  add("neighbors.local_stray_factor", [&](O& o) { o.neighbors.local_stray_factor = inf; });
  add("neighbors.local_stray_factor", [&](O& o) { o.neighbors.local_stray_factor = nan; });
  add("reeb.slab_width", [](O& o) { o.reeb.slab_width = 0.9; });
  add("reeb.slab_width", [](O& o) { o.reeb.slab_width = 101; });
  add("reeb.slab_width", [&](O& o) { o.reeb.slab_width = nan; });
  add("reeb.slab_width", [](O& o) { o.reeb.slab_width = -5; });
  add("reeb.slab_phase", [](O& o) { o.reeb.slab_phase = -0.1; });
  add("reeb.slab_phase", [](O& o) { o.reeb.slab_phase = 1.5; });
  add("reeb.slab_phase", [&](O& o) { o.reeb.slab_phase = nan; });
  add("reeb.gap_fill_straightness", [](O& o) { o.reeb.gap_fill_straightness = 1.01; });
  add("reeb.gap_fill_straightness", [](O& o) { o.reeb.gap_fill_straightness = -0.1; });
  add("reeb.min_component_fraction", [](O& o) { o.reeb.min_component_fraction = -0.1; });
  add("reeb.min_component_fraction", [](O& o) { o.reeb.min_component_fraction = 1.01; });
  add("reeb.min_component_fraction", [&](O& o) { o.reeb.min_component_fraction = nan; });
  add("kisses.pinch_ratio", [](O& o) { o.kisses.pinch_ratio = 1.5; });
  add("kisses.half_ratio", [](O& o) { o.kisses.half_ratio = -0.5; });
  add("kisses.max_chain", [](O& o) { o.kisses.max_chain = 0; });
  add("kisses.max_chain", [](O& o) { o.kisses.max_chain = 65; });
  add("loops.min_width", [](O& o) { o.loops.min_width = -1; });
  add("loops.min_width", [&](O& o) { o.loops.min_width = inf; });
  add("loops.inside_winding", [](O& o) { o.loops.inside_winding = 2; });
  add("loops.coherence_residual", [](O& o) { o.loops.coherence_residual = 11; });
  add("loops.facing_arcs", [](O& o) { o.loops.facing_arcs = -0.1; });
  add("loops.facing_arcs", [&](O& o) { o.loops.facing_arcs = nan; });
  add("bridges.max_gap", [](O& o) { o.bridges.max_gap = -1; });
  add("bridges.max_gap", [](O& o) { o.bridges.max_gap = 1001; });
  add("bridges.max_gap_radii", [](O& o) { o.bridges.max_gap_radii = -1; });
  add("bridges.max_gap_radii", [](O& o) { o.bridges.max_gap_radii = 101; });
  add("spurs.min_slabs", [](O& o) { o.spurs.min_slabs = -1; });
  add("spurs.min_slabs", [&](O& o) { o.spurs.min_slabs = nan; });
  add("spurs.min_reach", [](O& o) { o.spurs.min_reach = 101; });
  return bad;
}

TEST(SkeletonizeApi, EachOptionOutOfRangeIsNamedByItsPath) {
  const Cloud cloud = TubeScan(500);
  for (const BadOption& b : BadOptions()) {
    SCOPED_TRACE(b.name);
    const absl::Status s = ValidateOptions(b.options);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(s.message(), HasSubstr(b.name));
    // Validated in both modes, whichever stages the mode runs.
    for (bool raw : {false, true}) {
      SkeletonizeOptions o = b.options;
      o.raw = raw;
      auto r = skeletonize(View(cloud), o);
      EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
      EXPECT_THAT(r.status().message(), HasSubstr(b.name));
    }
  }
}

// The message names the option and gives its range as it would be written.
TEST(SkeletonizeApi, OutOfRangeMessageGivesTheBoundsInFull) {
  SkeletonizeOptions o;
  o.sampling.reduced_working_points = 10;
  EXPECT_THAT(ValidateOptions(o).message(),
              HasSubstr("sampling.reduced_working_points must be in [64, 16777216], got 10"));
  SkeletonizeOptions slab;
  slab.reeb.slab_width = 0.25;
  EXPECT_THAT(ValidateOptions(slab).message(), HasSubstr("reeb.slab_width must be in [1, 100], got 0.25"));
}

TEST(SkeletonizeApi, DefaultOptionsAreValid) {
  EXPECT_TRUE(ValidateOptions(SkeletonizeOptions{}).ok());
  SkeletonizeOptions raw;
  raw.raw = true;
  EXPECT_TRUE(ValidateOptions(raw).ok());
}

TEST(SkeletonizeApi, BoundaryOptionsAreValid) {
  using O = SkeletonizeOptions;
  std::vector<std::pair<std::string, void (*)(O&)>> edits = {
      {"K 2^31", [](O& o) { o.octree.max_points_per_leaf = 1u << 31; }},
      {"K 1", [](O& o) { o.octree.max_points_per_leaf = 1; }},
      {"depth 1", [](O& o) { o.octree.max_depth = 1; }},
      {"depth 20, floor 0", [](O& o) {
         o.octree.max_depth = 20;
         o.octree_graph.degenerate_floor = 0;
       }},
      {"floor 1", [](O& o) { o.octree_graph.degenerate_floor = 1; }},
      {"samples 64", [](O& o) { o.sampling.max_working_points = 64; }},
      {"samples 2^24", [](O& o) { o.sampling.max_working_points = 1u << 24; }},
      {"reduced to 64", [](O& o) {
         o.sampling.max_working_points = 1000;
         o.sampling.reduced_working_points = 64;
       }},
      {"reduced to 2^24", [](O& o) { o.sampling.reduced_working_points = 1u << 24; }},
      {"spacing 2", [](O& o) { o.neighbors.spacing_neighbors = 2; }},
      {"spacing 32", [](O& o) { o.neighbors.spacing_neighbors = 32; }},
      {"radius 0.5, no strays", [](O& o) {
         o.neighbors.edge_radius = 0.5;
         o.neighbors.stray_factor = 0;
         o.neighbors.local_stray_factor = 0;
       }},
      {"radius 4, strays 1.5", [](O& o) {
         o.neighbors.edge_radius = 4;
         o.neighbors.stray_factor = 1.5;
         o.neighbors.local_stray_factor = 1.5;
       }},
      {"strays 100", [](O& o) {
         o.neighbors.stray_factor = 100;
         o.neighbors.local_stray_factor = 100;
       }},
      {"slab 1, no gap fill, fraction 0", [](O& o) {
         o.reeb.slab_width = 1;
         o.reeb.gap_fill_straightness = 0;
         o.reeb.min_component_fraction = 0;
       }},
      {"slab 100, gap fill 1, fraction 1", [](O& o) {
         o.reeb.slab_width = 100;
         o.reeb.gap_fill_straightness = 1;
         o.reeb.min_component_fraction = 1;
       }},
      {"kisses 0", [](O& o) {
         o.kisses.pinch_ratio = 0;
         o.kisses.half_ratio = 0;
         o.kisses.max_chain = 1;
       }},
      {"kisses 1", [](O& o) {
         o.kisses.pinch_ratio = 1;
         o.kisses.half_ratio = 1;
         o.kisses.max_chain = 64;
       }},
      {"kisses off", [](O& o) { o.kisses.enabled = false; }},
      {"loops 0", [](O& o) {
         o.loops.min_width = 0;
         o.loops.inside_winding = 0;
         o.loops.coherence_residual = 0;
         o.loops.facing_arcs = 0;
       }},
      {"loops max", [](O& o) {
         o.loops.min_width = 100;
         o.loops.inside_winding = 1;
         o.loops.coherence_residual = 10;
         o.loops.facing_arcs = 1;
       }},
      {"no bridges, no spurs", [](O& o) {
         o.bridges.max_gap = 0;
         o.bridges.max_gap_radii = 0;
         o.spurs.min_slabs = 0;
         o.spurs.min_reach = 0;
       }},
      {"bridges and spurs max", [](O& o) {
         o.bridges.max_gap = 1000;
         o.bridges.max_gap_radii = 100;
         o.spurs.min_slabs = 100;
         o.spurs.min_reach = 100;
       }},
      {"no boundary nodes", [](O& o) { o.embedding.boundary_nodes = false; }},
  };
  const Cloud cloud = TubeScan(3000);
  for (const auto& [name, edit] : edits) {
    SCOPED_TRACE(name);
    SkeletonizeOptions o;
    edit(o);
    EXPECT_TRUE(ValidateOptions(o).ok()) << ValidateOptions(o);
    for (bool raw : {false, true}) {
      o.raw = raw;
      auto r = skeletonize(View(cloud), o);
      ASSERT_TRUE(r.ok()) << r.status() << (raw ? " (raw)" : "");
      ExpectWellFormed(*r);
    }
  }
}

// ---- Degenerate valid input ------------------------------------------------

TEST(SkeletonizeApi, OnePoint) {
  const float p[3] = {1, 2, 3};
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    o.compute_labels = true;
    auto r = skeletonize({p, 1}, o);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->nodes.size(), 1u);
    EXPECT_TRUE(r->edges.empty());
    EXPECT_DOUBLE_EQ(r->nodes[0].position[0], 1);
    EXPECT_DOUBLE_EQ(r->nodes[0].position[1], 2);
    EXPECT_DOUBLE_EQ(r->nodes[0].position[2], 3);
    EXPECT_DOUBLE_EQ(r->nodes[0].weight, 1);
    ASSERT_EQ(r->point_labels.size(), 1u);
    EXPECT_EQ(r->point_labels[0], 0u);
    EXPECT_EQ(r->stats.points, 1u);
    EXPECT_EQ(r->stats.components, 1u);
  }
}

TEST(SkeletonizeApi, TwoPoints) {
  const float p[6] = {0, 0, 0, 1, 0, 0};
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    auto r = skeletonize({p, 2}, o);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    ASSERT_GE(r->nodes.size(), 1u);
    ASSERT_LE(r->nodes.size(), 2u);
    EXPECT_EQ(r->stats.cycles, 0u);
    double weight = 0;
    for (const SkeletonNode& n : r->nodes) weight += n.weight;
    EXPECT_LE(weight, 2);
    for (const SkeletonNode& n : r->nodes) {
      EXPECT_GE(n.position[0], -1e-9);
      EXPECT_LE(n.position[0], 1 + 1e-9);
    }
  }
}

TEST(SkeletonizeApi, AllPointsEqual) {
  Cloud cloud;
  for (int i = 0; i < 5000; ++i) cloud.insert(cloud.end(), {4.f, -1.f, 0.5f});
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    o.compute_labels = true;
    auto r = skeletonize(View(cloud), o);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->nodes.size(), 1u);
    EXPECT_TRUE(r->edges.empty());
    EXPECT_NEAR(r->nodes[0].position[0], 4, 1e-6);
    EXPECT_NEAR(r->nodes[0].position[1], -1, 1e-6);
    EXPECT_NEAR(r->nodes[0].position[2], 0.5, 1e-6);
    EXPECT_DOUBLE_EQ(r->nodes[0].weight, 5000);
    for (std::uint32_t l : r->point_labels) EXPECT_EQ(l, 0u);
    EXPECT_EQ(r->stats.octree_depth, 20u);
  }
}

Cloud LineCloud(std::array<double, 3> origin, std::array<double, 3> dir, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> t(0, 10);
  Cloud cloud;
  for (int i = 0; i < 4000; ++i) {
    const double s = t(rng);
    for (int a = 0; a < 3; ++a) cloud.push_back(float(origin[a] + dir[a] * s));
  }
  return cloud;
}

void ExpectOnLine(const Skeleton& r, std::array<double, 3> origin, std::array<double, 3> dir) {
  const double dd = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
  for (const SkeletonNode& n : r.nodes) {
    double s = 0;
    for (int a = 0; a < 3; ++a) s += (n.position[a] - origin[a]) * dir[a];
    s /= dd;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(n.position[a], origin[a] + s * dir[a], 1e-3);
    EXPECT_GE(s, -1e-3);
    EXPECT_LE(s, 10 + 1e-3);
  }
}

struct Mode {
  const char* name;
  bool raw;
};
constexpr Mode kModes[] = {{"default", false}, {"raw", true}};

TEST(SkeletonizeApi, AxisAlignedCollinearPointsGiveAPath) {
  for (int axis = 0; axis < 3; ++axis) {
    std::array<double, 3> dir{0, 0, 0};
    dir[axis] = 1;
    const std::array<double, 3> origin{1, -2, 0.5};
    const Cloud cloud = LineCloud(origin, dir, 5 + axis);
    for (const Mode& m : kModes) {
      const std::string where = std::string(m.name) + " axis " + std::to_string(axis);
      SCOPED_TRACE(where);
      SkeletonizeOptions o;
      o.raw = m.raw;
      auto r = skeletonize(View(cloud), o);
      ASSERT_TRUE(r.ok()) << r.status();
      ExpectWellFormed(*r);
      const SkeletonTopology topo = ComputeTopology(*r);
      // The paper's plain output keeps Eq. 2.2's verdicts: where a line
      // crosses a small leaf's corner next to a larger leaf, the criterion
      // fails and the raw skeleton has several pieces. The default pipeline
      // joins neighbouring points whatever the cells.
      if (!m.raw) {
        EXPECT_EQ(topo.components, 1u);
        EXPECT_EQ(topo.endpoints, 2u);
      }
      EXPECT_EQ(topo.cycles, 0u);
      EXPECT_EQ(topo.junctions, 0u);
      EXPECT_GE(r->nodes.size(), 2u);
      ExpectOnLine(*r, origin, dir);
    }
  }
}

TEST(SkeletonizeApi, DiagonalCollinearPointsGiveAPath) {
  // Default options. A line along a face diagonal and a generic line in 3-D.
  const std::array<std::array<double, 3>, 2> dirs = {{{1, 1, 0}, {0.3, -0.5, 0.2}}};
  for (const auto& dir : dirs) {
    const std::array<double, 3> origin{1, 2, 0};
    const Cloud cloud = LineCloud(origin, dir, 5);
    const std::string where = "dir " + std::to_string(dir[0]) + " " + std::to_string(dir[1]) + " " +
                              std::to_string(dir[2]);
    SCOPED_TRACE(where);
    auto r = skeletonize(View(cloud));
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    ExpectOnLine(*r, origin, dir);
    const SkeletonTopology topo = ComputeTopology(*r);
    EXPECT_EQ(topo.cycles, 0u);
    EXPECT_EQ(topo.junctions, 0u);
    EXPECT_EQ(topo.components, 1u);
    EXPECT_EQ(topo.endpoints, 2u);
  }
}

TEST(SkeletonizeApi, DiagonalCollinearPointsInRawModeAreValid) {
  // The paper's octree graph of a diagonal line is no path (a large leaf
  // touches several small ones); the result must still be valid, acyclic and
  // on the line.
  const std::array<double, 3> origin{1, 2, 0}, dir{0.3, -0.5, 0.2};
  const Cloud cloud = LineCloud(origin, dir, 5);
  SkeletonizeOptions o;
  o.raw = true;
  auto r = skeletonize(View(cloud), o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectWellFormed(*r);
  ExpectOnLine(*r, origin, dir);
  const SkeletonTopology topo = ComputeTopology(*r);
  EXPECT_EQ(topo.cycles, 0u);
  EXPECT_GE(topo.components, 1u);
}

// Valid input is never refused: a cloud of many small separate clusters (each
// below reeb.min_component_fraction of the points) still gets a skeleton.
TEST(SkeletonizeApi, ScatteredSmallClustersGiveASkeleton) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0, 0.01);
  Cloud cloud;
  for (int cx = 0; cx < 15; ++cx) {
    for (int cy = 0; cy < 15; ++cy) {
      for (int i = 0; i < 20; ++i) {
        cloud.insert(cloud.end(), {float(cx + g(rng)), float(cy + g(rng)), float(g(rng))});
      }
    }
  }
  for (bool raw : {false, true}) {
    SCOPED_TRACE(raw ? "raw" : "default");
    SkeletonizeOptions o;
    o.raw = raw;
    o.compute_labels = true;
    auto r = skeletonize(View(cloud), o);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    EXPECT_GE(r->nodes.size(), 1u);
  }
}

TEST(SkeletonizeApi, CoplanarDiskIsOneComponent) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1, 1);
  Cloud cloud;
  while (cloud.size() < 3 * 6000) {
    const double x = u(rng), y = u(rng);
    if (x * x + y * y > 1) continue;
    cloud.insert(cloud.end(), {float(x), float(y), 3.f});
  }
  for (bool raw : {false, true}) {
    SkeletonizeOptions o;
    o.raw = raw;
    auto r = skeletonize(View(cloud), o);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectWellFormed(*r);
    EXPECT_EQ(ComputeTopology(*r).components, 1u);
    for (const SkeletonNode& n : r->nodes) {
      EXPECT_NEAR(n.position[2], 3, 1e-4);
      EXPECT_LE(std::hypot(n.position[0], n.position[1]), 1 + 1e-6);
    }
  }
}

// ---- Stats, labels and modes -----------------------------------------------

TEST(SkeletonizeApi, StatsAreFilled) {
  const Cloud cloud = TubeScan(20000);
  auto r = skeletonize(View(cloud));
  ASSERT_TRUE(r.ok()) << r.status();
  const SkeletonStats& s = r->stats;
  EXPECT_EQ(s.points, 20000u);
  // Default pipeline: graph vertices are the working points (at most the
  // cap; distinct points of a scan are each their own sample below it).
  EXPECT_GT(s.graph_vertices, 19000u);
  EXPECT_LE(s.graph_vertices, 20000u);
  EXPECT_GT(s.graph_edges, s.graph_vertices);  // about ten neighbours each on a surface
  EXPECT_GT(s.reduced_vertices, 1u);
  EXPECT_LT(s.reduced_vertices, s.graph_vertices);
  EXPECT_EQ(s.e_merges + s.v_merges, 0u);  // no E/V reduction
  EXPECT_GT(s.octree_depth, 0u);
  EXPECT_LE(s.octree_depth, 20u);
  EXPECT_EQ(s.skeleton_nodes, r->nodes.size());
  EXPECT_EQ(s.skeleton_edges, r->edges.size());
  const SkeletonTopology topo = ComputeTopology(*r);
  EXPECT_EQ(s.components, topo.components);
  EXPECT_EQ(s.cycles, topo.cycles);
  EXPECT_LT(s.stray_points, s.points / 100);
  for (double t : {s.seconds_validate, s.seconds_octree, s.seconds_graph, s.seconds_reduce,
                   s.seconds_refine, s.seconds_total}) {
    EXPECT_GE(t, 0);
    EXPECT_TRUE(std::isfinite(t));
  }
  EXPECT_GE(s.seconds_total, s.seconds_octree);
  ExpectWellFormed(*r);

  // A lower cap: fewer working points, never more than the cap.
  SkeletonizeOptions capped;
  capped.sampling.max_working_points = 1000;
  auto rc = skeletonize(View(cloud), capped);
  ASSERT_TRUE(rc.ok()) << rc.status();
  EXPECT_LE(rc->stats.graph_vertices, 1000u);
  EXPECT_GT(rc->stats.graph_vertices, 100u);
  EXPECT_EQ(rc->stats.points, 20000u);

  // Raw: the paper's octree with K = ceil(sqrt(N)), or the K asked for.
  SkeletonizeOptions raw;
  raw.raw = true;
  auto rr = skeletonize(View(cloud), raw);
  ASSERT_TRUE(rr.ok()) << rr.status();
  const SkeletonStats& p = rr->stats;
  EXPECT_EQ(p.max_points_per_leaf, 142u);  // ceil(sqrt(20000))
  EXPECT_GT(p.leaves, 1u);
  EXPECT_EQ(p.graph_vertices, p.leaves);
  EXPECT_GT(p.graph_edges, 0u);
  EXPECT_LE(p.graph_edges, p.candidate_edges);
  EXPECT_GT(p.reduced_vertices, 0u);
  EXPECT_EQ(p.reduced_vertices + p.e_merges + p.v_merges, p.graph_vertices);
  EXPECT_EQ(p.stray_points, 0u);
  EXPECT_EQ(p.skeleton_nodes, p.reduced_vertices);
  raw.octree.max_points_per_leaf = 37;
  auto r2 = skeletonize(View(cloud), raw);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->stats.max_points_per_leaf, 37u);
  EXPECT_GT(r2->stats.leaves, p.leaves);
}

// Labels are valid node indices or kNoNode, and each node's weight is the
// number of points labelled with it (boundary nodes: none).
void ExpectLabelsValid(const Skeleton& s, std::size_t n, std::size_t* no_node) {
  ASSERT_EQ(s.point_labels.size(), n);
  *no_node = 0;
  std::vector<double> weight(s.nodes.size(), 0);
  for (std::uint32_t l : s.point_labels) {
    if (l == Skeleton::kNoNode) {
      ++*no_node;
      continue;
    }
    ASSERT_LT(l, s.nodes.size());
    weight[l] += 1;
  }
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    EXPECT_EQ(weight[i], s.nodes[i].weight) << "node " << i;
  }
}

TEST(SkeletonizeApi, LabelsOnlyWhenAsked) {
  const Cloud cloud = TubeScan(20000);
  auto without = skeletonize(View(cloud));
  ASSERT_TRUE(without.ok());
  EXPECT_TRUE(without->point_labels.empty());

  SkeletonizeOptions o;
  o.compute_labels = true;
  auto with = skeletonize(View(cloud), o);
  ASSERT_TRUE(with.ok()) << with.status();
  std::size_t no_node = 0;
  ExpectLabelsValid(*with, 20000, &no_node);
  // A clean tube: the only unlabelled points are the stray ones.
  EXPECT_EQ(no_node, with->stats.stray_points);
  // Labels do not change the skeleton.
  ASSERT_EQ(with->nodes.size(), without->nodes.size());
  EXPECT_EQ(with->edges, without->edges);
  // Every node of positive weight is a Reeb node; the others are boundary
  // nodes, each between two weighted nodes.
  std::vector<int> degree(with->nodes.size(), 0);
  for (const auto& e : with->edges) {
    ++degree[e[0]];
    ++degree[e[1]];
  }
  for (std::size_t i = 0; i < with->nodes.size(); ++i) {
    if (with->nodes[i].weight == 0) {
      EXPECT_EQ(degree[i], 2) << "boundary node " << i;
    }
  }
}

TEST(SkeletonizeApi, LabelsWithOutliersMarkStrayPoints) {
  synthetic::ScanOptions so;
  so.points = 20000;
  so.outliers = 0.01;
  so.seed = 8;
  const Cloud cloud = synthetic::GenerateScan(synthetic::Shape::kRing, so).xyz;
  const std::size_t n = cloud.size() / 3;
  ASSERT_EQ(n, 20200u);
  SkeletonizeOptions o;
  o.compute_labels = true;
  auto r = skeletonize(View(cloud), o);
  ASSERT_TRUE(r.ok()) << r.status();
  std::size_t no_node = 0;
  ExpectLabelsValid(*r, n, &no_node);
  EXPECT_GT(r->stats.stray_points, 0u);
  EXPECT_GE(no_node, r->stats.stray_points);
  // kNoNode only for stray points and dropped components: never most points.
  EXPECT_LT(no_node, n / 10);
  // Surface points (the first 20000) are nearly all labelled; outliers in the
  // air, farther than 0.6 (about 3.5 spacings) from the surface, are not.
  std::size_t surface_unlabelled = 0, far = 0, far_labelled = 0;
  for (std::size_t i = 0; i < 20000; ++i) surface_unlabelled += r->point_labels[i] == Skeleton::kNoNode;
  for (std::size_t i = 20000; i < n; ++i) {
    const double x = cloud[3 * i], y = cloud[3 * i + 1], z = cloud[3 * i + 2];
    const double to_surface = std::abs(std::hypot(std::hypot(x, y) - 6, z) - 1);  // ring: R 6, r 1
    if (to_surface < 0.6) continue;
    ++far;
    far_labelled += r->point_labels[i] != Skeleton::kNoNode;
  }
  EXPECT_LT(surface_unlabelled, 200u);
  EXPECT_GT(far, 50u);
  EXPECT_EQ(far_labelled, 0u) << "of " << far << " outliers far from the surface";
}

TEST(SkeletonizeApi, RawModeLabelsEveryPoint) {
  const Cloud cloud = TubeScan(20000);
  SkeletonizeOptions o;
  o.raw = true;
  o.compute_labels = true;
  auto r = skeletonize(View(cloud), o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectWellFormed(*r);
  std::size_t no_node = 0;
  ExpectLabelsValid(*r, 20000, &no_node);
  EXPECT_EQ(no_node, 0u);
  EXPECT_EQ(r->stats.stray_points, 0u);
  EXPECT_GT(r->stats.e_merges + r->stats.v_merges, 0u);  // raw = E/V reduction
  // Raw nodes are weighted centroids: weight sums to N, and each node sits at
  // the centroid of its labelled points.
  double weight = 0;
  for (const SkeletonNode& n : r->nodes) weight += n.weight;
  EXPECT_DOUBLE_EQ(weight, 20000);
  std::vector<std::array<double, 4>> sum(r->nodes.size(), {0, 0, 0, 0});
  for (std::size_t i = 0; i < 20000; ++i) {
    auto& s = sum[r->point_labels[i]];
    for (int a = 0; a < 3; ++a) s[a] += cloud[3 * i + a];
    s[3] += 1;
  }
  for (std::size_t v = 0; v < r->nodes.size(); ++v) {
    EXPECT_DOUBLE_EQ(sum[v][3], r->nodes[v].weight);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(r->nodes[v].position[a], sum[v][a] / sum[v][3], 1e-4);
  }
}

TEST(SkeletonizeApi, RawModeIsThePapersPipelineExactly) {
  // raw = true: octree with K = ceil(sqrt(N)), Eq. 2.2 octree graph, E/V
  // reduction with the default readings, weighted centroids: nothing else.
  for (synthetic::Shape shape : {synthetic::Shape::kTube, synthetic::Shape::kY}) {
    SCOPED_TRACE(std::string(synthetic::ShapeName(shape)));
    const Cloud cloud = TubeScan(12000, 9, shape);
    for (std::uint32_t k : {0u, 25u}) {
      SkeletonizeOptions o;
      o.raw = true;
      o.compute_labels = true;
      o.octree.max_points_per_leaf = k;
      auto got = skeletonize(View(cloud), o);
      ASSERT_TRUE(got.ok()) << got.status();

      OctreeOptions oo;
      oo.max_points_per_leaf = k == 0 ? 110 : k;  // ceil(sqrt(12000)) = 110
      auto tree = BuildOctree(View(cloud), oo, nullptr);
      ASSERT_TRUE(tree.ok());
      auto graph = BuildOctreeGraph(*tree, View(cloud), GraphOptions{}, nullptr);
      ASSERT_TRUE(graph.ok());
      auto reduced = ReduceGraph(*graph, ReductionOptions{}, nullptr);
      ASSERT_TRUE(reduced.ok());
      auto want = EmbedReducedGraph(View(cloud), *tree, *reduced, true, nullptr);
      ASSERT_TRUE(want.ok());

      EXPECT_EQ(got->stats.max_points_per_leaf, oo.max_points_per_leaf);
      EXPECT_EQ(got->stats.leaves, tree->leaves.size());
      EXPECT_EQ(got->stats.graph_edges, graph->edges.size());
      EXPECT_EQ(got->stats.e_merges, reduced->e_merges);
      EXPECT_EQ(got->stats.v_merges, reduced->v_merges);
      ASSERT_EQ(got->nodes.size(), reduced->moments.size());
      for (std::size_t v = 0; v < got->nodes.size(); ++v) {
        EXPECT_EQ(got->nodes[v].position, reduced->moments[v].mean) << "node " << v;
        EXPECT_EQ(got->nodes[v].weight, reduced->moments[v].count) << "node " << v;
        EXPECT_EQ(got->nodes[v].radius, want->nodes[v].radius) << "node " << v;
      }
      EXPECT_EQ(got->edges, reduced->edges);
      EXPECT_EQ(got->point_labels, want->point_labels);
    }
  }
}

// ---- Cancellation and progress ---------------------------------------------

TEST(SkeletonizeApi, CancelBeforeRun) {
  const Cloud cloud = TubeScan(5000);
  RunControl control;
  control.Cancel();
  EXPECT_EQ(skeletonize(View(cloud), {}, &control).status().code(), absl::StatusCode::kCancelled);
  SkeletonizeOptions raw;
  raw.raw = true;
  EXPECT_EQ(skeletonize(View(cloud), raw, &control).status().code(), absl::StatusCode::kCancelled);
}

Cloud LargeCylinder(std::size_t n) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0, 1);
  Cloud c;
  c.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2 * M_PI * u(rng);
    c.push_back(float(std::cos(phi)));
    c.push_back(float(std::sin(phi)));
    c.push_back(float(20 * u(rng)));
  }
  return c;
}

TEST(SkeletonizeApi, CancelFromAnotherThreadDuringALargeRun) {
  const Cloud cloud = LargeCylinder(2000000);
  std::promise<void> started, cancelled;
  std::shared_future<void> cancelled_f = cancelled.get_future().share();
  std::atomic<bool> first{true};
  RunControl control([&](Phase, double) {
    // On the first report (end of validation), hand over to the other thread
    // and wait until it has cancelled: the run is then certainly in flight.
    if (first.exchange(false)) {
      started.set_value();
      cancelled_f.wait();
    }
  });
  std::thread canceller([&] {
    started.get_future().wait();
    control.Cancel();
    cancelled.set_value();
  });
  auto r = skeletonize(View(cloud), {}, &control);
  canceller.join();
  EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled) << r.status();
}

TEST(SkeletonizeApi, CancelFromAnotherThreadWhileRunning) {
  // No hand-over: cancel as soon as the octree phase has reported. Whatever
  // the timing, the run ends (status only).
  const Cloud cloud = LargeCylinder(2000000);
  std::promise<void> octree_done;
  std::atomic<bool> signalled{false};
  RunControl control([&](Phase phase, double) {
    if (phase >= Phase::kOctree && !signalled.exchange(true)) octree_done.set_value();
  });
  std::thread canceller([&] {
    octree_done.get_future().wait();
    control.Cancel();
  });
  SkeletonizeOptions o;
  o.raw = true;
  o.octree.max_points_per_leaf = 8;  // a large graph: the reduction takes a while
  auto r = skeletonize(View(cloud), o, &control);
  canceller.join();
  EXPECT_TRUE(r.ok() || r.status().code() == absl::StatusCode::kCancelled) << r.status();
  EXPECT_TRUE(control.cancelled());
}

TEST(SkeletonizeApi, ProgressPhasesInOrder) {
  const Cloud cloud = TubeScan(20000);
  for (bool raw : {false, true}) {
    SCOPED_TRACE(raw);
    std::vector<std::pair<Phase, double>> reports;
    RunControl control([&](Phase phase, double fraction) { reports.push_back({phase, fraction}); });
    SkeletonizeOptions o;
    o.raw = raw;
    o.octree.max_points_per_leaf = raw ? 6 : 0;  // many merges: intermediate reduce reports
    auto r = skeletonize(View(cloud), o, &control);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_FALSE(reports.empty());
    std::vector<bool> seen(5, false);
    for (std::size_t i = 0; i < reports.size(); ++i) {
      const auto [phase, fraction] = reports[i];
      EXPECT_GE(fraction, 0);
      EXPECT_LE(fraction, 1);
      seen[int(phase)] = true;
      if (i > 0) {
        EXPECT_GE(int(phase), int(reports[i - 1].first)) << "report " << i;
        if (phase == reports[i - 1].first) {
          EXPECT_GE(fraction, reports[i - 1].second) << "report " << i;
        }
      }
    }
    for (int p = 0; p < 5; ++p) EXPECT_TRUE(seen[p]) << "phase " << PhaseName(Phase(p));
    EXPECT_EQ(reports.back().first, Phase::kRefine);
    EXPECT_EQ(reports.back().second, 1);
  }
}

TEST(SkeletonizeApi, PhaseNames) {
  EXPECT_EQ(PhaseName(Phase::kOctree), "octree");
  EXPECT_EQ(PhaseName(Phase::kGraph), "graph");
  for (int p = 0; p < 5; ++p) EXPECT_FALSE(PhaseName(Phase(p)).empty());
}

// ---- Determinism -------------------------------------------------------------

void ExpectIdentical(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      // Bit-exact.
      EXPECT_EQ(a.nodes[i].position[k], b.nodes[i].position[k]) << "node " << i << " axis " << k;
    }
    EXPECT_EQ(a.nodes[i].weight, b.nodes[i].weight) << "node " << i;
    EXPECT_EQ(a.nodes[i].radius, b.nodes[i].radius) << "node " << i;
  }
  EXPECT_EQ(a.edges, b.edges);
}

TEST(SkeletonizeApi, ShuffledInputGivesTheSameSkeleton) {
  struct Case {
    synthetic::Shape shape;
    bool raw;
    std::uint64_t points;
    std::uint32_t max_working_points;  // 0: default
  };
  const Case cases[] = {
      {synthetic::Shape::kTube, false, 20000, 0},
      {synthetic::Shape::kY, false, 20000, 0},
      {synthetic::Shape::kGenus2, false, 20000, 0},
      // Above the cap: samples are local runs.
      {synthetic::Shape::kTree, false, 30000, 4096},
      {synthetic::Shape::kRing, true, 20000, 0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(synthetic::ShapeName(c.shape)) + (c.raw ? " raw" : "") + " cap " +
                 std::to_string(c.max_working_points));
    synthetic::ScanOptions so;
    so.points = c.points;
    so.seed = 4;
    so.noise = 0.05;
    so.outliers = 0.005;
    const Cloud cloud = synthetic::GenerateScan(c.shape, so).xyz;
    std::vector<std::uint32_t> perm;
    const Cloud shuffled = testing_util::Shuffled(cloud, 99, &perm);
    SkeletonizeOptions o;
    o.raw = c.raw;
    if (c.max_working_points) o.sampling.max_working_points = c.max_working_points;
    o.compute_labels = true;
    auto a = skeletonize(View(cloud), o);
    auto b = skeletonize(View(shuffled), o);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    if (c.max_working_points) {
      EXPECT_LE(a->stats.graph_vertices, c.max_working_points);
    }
    ExpectIdentical(*a, *b);
    // Labels follow their points.
    ASSERT_EQ(b->point_labels.size(), perm.size());
    std::size_t mismatched = 0;
    for (std::size_t i = 0; i < perm.size(); ++i) mismatched += b->point_labels[i] != a->point_labels[perm[i]];
    EXPECT_EQ(mismatched, 0u);
    // And a second run on the same input is identical too.
    auto again = skeletonize(View(cloud), o);
    ASSERT_TRUE(again.ok());
    ExpectIdentical(*a, *again);
    EXPECT_EQ(a->point_labels, again->point_labels);
  }
}

TEST(SkeletonizeApi, RunsOnOtherThreadsAreIdentical) {
  const Cloud cloud = TubeScan(20000, 6, synthetic::Shape::kY);
  auto a = skeletonize(View(cloud));
  ASSERT_TRUE(a.ok());
  // Two runs at once on other threads, sharing the input.
  std::vector<absl::StatusOr<Skeleton>> results(2);
  std::vector<std::thread> threads;
  for (auto& r : results) threads.emplace_back([&cloud, &r] { r = skeletonize(View(cloud)); });
  for (std::thread& t : threads) t.join();
  for (const auto& r : results) {
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectIdentical(*a, *r);
  }
}

}  // namespace
}  // namespace ogskel
