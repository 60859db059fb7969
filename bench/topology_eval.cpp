// topology_eval: success rates of the default pipeline on synthetic scans.
// For every shape x condition x seed it skeletonizes a scan and compares the
// topology with the ground truth (one component; cycles and endpoints equal;
// junctions equal except for genus2, where two branch points may merge).
// Usage: topology_eval [--points N] [--seeds S] [--raw] [--set OPTION=VALUE]...
// --set changes one SkeletonizeOptions field for an ablation, e.g.
// --set spurs.min_reach=0 (see SetOption for the names).
// Prints a Markdown table (successes / seeds per cell) and a total line.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "ogskel/core/skeletonize.h"
#include "ogskel/synthetic/shapes.h"

namespace {

struct Condition {
  const char* name;
  void (*apply)(ogskel::synthetic::ScanOptions&);
};

const Condition kConditions[] = {
    {"clean", [](ogskel::synthetic::ScanOptions&) {}},
    {"noise 5%", [](ogskel::synthetic::ScanOptions& o) { o.noise = 0.05; }},
    {"noise 15%", [](ogskel::synthetic::ScanOptions& o) { o.noise = 0.15; }},
    {"outliers 2%", [](ogskel::synthetic::ScanOptions& o) { o.outliers = 0.02; }},
    {"5 holes", [](ogskel::synthetic::ScanOptions& o) { o.holes = 5; }},
    {"one-sided", [](ogskel::synthetic::ScanOptions& o) { o.one_sided = true; }},
    {"density 5:1", [](ogskel::synthetic::ScanOptions& o) { o.density_gradient = 4; }},
    {"rotated", [](ogskel::synthetic::ScanOptions& o) { o.random_rotation = true; }},
    {"all at once", [](ogskel::synthetic::ScanOptions& o) {
       o.one_sided = true;
       o.noise = 0.05;
       o.random_rotation = true;
       o.outliers = 0.01;
     }},
};

// Sets one numeric or boolean option by its path in SkeletonizeOptions; false
// for an unknown name.
bool SetOption(ogskel::SkeletonizeOptions& o, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return false;
  const std::string name = assignment.substr(0, eq);
  const double v = std::atof(assignment.c_str() + eq + 1);
#define OGSKEL_OPTION(path, field)   \
  if (name == path) {                \
    o.field = decltype(o.field)(v); \
    return true;                     \
  }
  OGSKEL_OPTION("sampling.max_working_points", sampling.max_working_points)
  OGSKEL_OPTION("neighbors.edge_radius", neighbors.edge_radius)
  OGSKEL_OPTION("neighbors.stray_factor", neighbors.stray_factor)
  OGSKEL_OPTION("reeb.slab_width", reeb.slab_width)
  OGSKEL_OPTION("reeb.gap_fill_straightness", reeb.gap_fill_straightness)
  OGSKEL_OPTION("reeb.min_component_fraction", reeb.min_component_fraction)
  OGSKEL_OPTION("kisses.enabled", kisses.enabled)
  OGSKEL_OPTION("loops.min_width", loops.min_width)
  OGSKEL_OPTION("loops.inside_winding", loops.inside_winding)
  OGSKEL_OPTION("bridges.max_gap", bridges.max_gap)
  OGSKEL_OPTION("spurs.min_slabs", spurs.min_slabs)
  OGSKEL_OPTION("spurs.min_reach", spurs.min_reach)
  OGSKEL_OPTION("embedding.boundary_nodes", embedding.boundary_nodes)
#undef OGSKEL_OPTION
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t points = 100000;
  int seeds = 4;
  bool raw = false;
  ogskel::SkeletonizeOptions base;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--points") && i + 1 < argc) points = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--raw")) raw = true;
    else if (!std::strcmp(argv[i], "--set") && i + 1 < argc && SetOption(base, argv[i + 1])) ++i;
    else {
      std::fprintf(stderr,
                   "usage: topology_eval [--points N] [--seeds S] [--raw] [--set OPTION=VALUE]...\n");
      return 2;
    }
  }
  using ogskel::synthetic::Shape;
  const Shape shapes[] = {Shape::kTube, Shape::kRing, Shape::kY, Shape::kGenus2, Shape::kTree};
  std::printf("| condition |");
  for (Shape s : shapes) std::printf(" %s |", std::string(ogskel::synthetic::ShapeName(s)).c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < std::size(shapes); ++i) std::printf("---|");
  std::printf("\n");
  int good_total = 0, runs = 0;
  for (const Condition& c : kConditions) {
    std::printf("| %s |", c.name);
    for (Shape shape : shapes) {
      int good = 0;
      for (int seed = 1; seed <= seeds; ++seed) {
        ogskel::synthetic::ScanOptions o;
        o.points = points;
        o.seed = std::uint64_t(seed);
        c.apply(o);
        const auto scan = ogskel::synthetic::GenerateScan(shape, o);
        ogskel::SkeletonizeOptions so = base;
        so.raw = raw;
        auto sk = ogskel::skeletonize({scan.xyz.data(), scan.xyz.size() / 3}, so);
        if (!sk.ok()) continue;
        const auto t = ogskel::ComputeTopology(*sk);
        const bool ok = t.components == 1 && int(t.cycles) == scan.truth.cycles &&
                        int(t.endpoints) == scan.truth.endpoints &&
                        (shape == Shape::kGenus2 || int(t.junctions) == scan.truth.junctions);
        good += ok;
      }
      good_total += good;
      runs += seeds;
      std::printf(" %d/%d |", good, seeds);
    }
    std::printf("\n");
  }
  std::printf("\nTotal: %d of %d runs with the true topology (%.0f%%), %llu points per scan.\n",
              good_total, runs, 100.0 * good_total / runs, static_cast<unsigned long long>(points));
  return 0;
}
