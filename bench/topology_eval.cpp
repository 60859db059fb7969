// topology_eval: success rates of the default pipeline on synthetic scans.
// For every point count x shape x condition x seed it skeletonizes a scan and
// compares the topology with the ground truth (one component; cycles and
// endpoints equal; junctions equal except where two branch points may merge or
// a crossing of degree 4 may split in two: genus2, pretzel, windows, plate).
// Usage: topology_eval [--points N[,N...]] [--seeds S] [--shapes a,b,...] [--raw]
//                      [--set OPTION=VALUE]... [--verbose]
// --points defaults to 15000,100000 (issue 8: loops on tubes of 10-20k points
// and the 100k of RESULTS.md); --shapes to every shape of
// ogskel/synthetic/shapes.h. --set changes one SkeletonizeOptions field for an
// ablation, e.g. --set spurs.min_reach=0 (any option of the CLI, by its path).
// --verbose prints each failed run (what it got, what is true) on stderr.
// Prints one Markdown table per point count (successes / seeds per cell, a
// total per shape, and per condition the share of turn-backs, see TurnBacks)
// and a total line each.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/options/option_table.h"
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

// Sets one option by its path in SkeletonizeOptions ("reeb.slab_width") or
// its flat name, through the option table the CLI and the wire format use;
// false for an unknown name or a value that does not parse (said on stderr).
bool SetOption(ogskel::SkeletonizeOptions& o, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return false;
  const std::string name = assignment.substr(0, eq);
  const ogskel::options::OptionInfo* info = ogskel::options::FindOption(name);
  if (info == nullptr) return false;
  const absl::Status set = ogskel::options::SetFromText(*info, std::string_view(assignment).substr(eq + 1), &o);
  if (!set.ok()) {
    std::fprintf(stderr, "topology_eval: --set %s: %s\n", name.c_str(), std::string(set.message()).c_str());
  }
  return set.ok();
}

// How jagged the skeleton is, which the topology does not show: of the nodes
// with two edges, those where the skeleton turns back (the two edges make an
// angle under 90 degrees; a smooth curve's nodes have about 180). A zigzag
// along a branch is nothing a careful person would draw.
struct TurnBackCount {
  std::size_t turn_backs = 0;
  std::size_t interior = 0;  // nodes with two edges
};
TurnBackCount TurnBacks(const ogskel::Skeleton& sk) {
  std::vector<std::vector<std::uint32_t>> adj(sk.nodes.size());
  for (const auto& [a, b] : sk.edges) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  TurnBackCount out;
  for (std::size_t v = 0; v < adj.size(); ++v) {
    if (adj[v].size() != 2) continue;
    ++out.interior;
    const auto& p = sk.nodes[v].position;
    const auto& a = sk.nodes[adj[v][0]].position;
    const auto& b = sk.nodes[adj[v][1]].position;
    double dot = 0;
    for (std::size_t k = 0; k < 3; ++k) dot += (a[k] - p[k]) * (b[k] - p[k]);
    out.turn_backs += dot > 0;
  }
  return out;
}

std::string Percent(std::size_t part, std::size_t whole) {
  if (whole == 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f%%", 100.0 * double(part) / double(whole));
  return buf;
}

bool JunctionsMayDiffer(ogskel::synthetic::Shape shape) {
  using ogskel::synthetic::Shape;
  return shape == Shape::kGenus2 || shape == Shape::kPretzel || shape == Shape::kWindows ||
         shape == Shape::kPlate;
}

}  // namespace

int main(int argc, char** argv) {
  using ogskel::synthetic::Shape;
  std::vector<std::uint64_t> point_counts = {15000, 100000};
  std::vector<Shape> shapes(std::begin(ogskel::synthetic::kAllShapes),
                            std::end(ogskel::synthetic::kAllShapes));
  int seeds = 4;
  bool raw = false, verbose = false;
  ogskel::SkeletonizeOptions base;
  bool ok_args = true;
  for (int i = 1; i < argc && ok_args; ++i) {
    if (!std::strcmp(argv[i], "--points") && i + 1 < argc) {
      point_counts.clear();
      for (const std::string& n : std::vector<std::string>(absl::StrSplit(argv[++i], ','))) {
        const std::uint64_t v = std::strtoull(n.c_str(), nullptr, 10);
        if (v == 0) ok_args = false;
        point_counts.push_back(v);
      }
    } else if (!std::strcmp(argv[i], "--shapes") && i + 1 < argc) {
      shapes.clear();
      for (const std::string& n : std::vector<std::string>(absl::StrSplit(argv[++i], ','))) {
        auto shape = ogskel::synthetic::ParseShape(n);
        if (!shape.ok()) {
          std::fprintf(stderr, "%s\n", std::string(shape.status().message()).c_str());
          return 2;
        }
        shapes.push_back(*shape);
      }
    } else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
      ok_args = seeds > 0;
    } else if (!std::strcmp(argv[i], "--raw")) {
      raw = true;
    } else if (!std::strcmp(argv[i], "--verbose")) {
      verbose = true;
    } else if (!std::strcmp(argv[i], "--set") && i + 1 < argc && SetOption(base, argv[i + 1])) {
      ++i;
    } else {
      ok_args = false;
    }
  }
  if (!ok_args || shapes.empty() || point_counts.empty()) {
    std::fprintf(stderr,
                 "usage: topology_eval [--points N[,N...]] [--seeds S] [--shapes a,b,...] [--raw] "
                 "[--set OPTION=VALUE]... [--verbose]\n");
    return 2;
  }
  for (std::uint64_t points : point_counts) {
    std::printf("\n%llu points per scan%s:\n\n| condition |", static_cast<unsigned long long>(points),
                raw ? " (raw)" : "");
    for (Shape s : shapes) std::printf(" %s |", std::string(ogskel::synthetic::ShapeName(s)).c_str());
    std::printf(" turn-backs |\n|---|");
    for (std::size_t i = 0; i <= shapes.size(); ++i) std::printf("---|");
    std::printf("\n");
    std::vector<int> per_shape(shapes.size(), 0);
    int good_total = 0, runs = 0;
    TurnBackCount all_turns;
    for (const Condition& c : kConditions) {
      std::printf("| %s |", c.name);
      TurnBackCount row_turns;
      for (std::size_t si = 0; si < shapes.size(); ++si) {
        const Shape shape = shapes[si];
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
          const auto report = [&](const std::string& what) {
            if (!verbose) return;
            std::fprintf(stderr, "failed: %s, %s, seed %d: %s\n",
                         std::string(ogskel::synthetic::ShapeName(shape)).c_str(), c.name, seed, what.c_str());
          };
          if (!sk.ok()) {
            report(sk.status().ToString());
            continue;
          }
          const TurnBackCount turns = TurnBacks(*sk);
          row_turns.turn_backs += turns.turn_backs;
          row_turns.interior += turns.interior;
          const auto t = ogskel::ComputeTopology(*sk);
          const bool ok = t.components == 1 && int(t.cycles) == scan.truth.cycles &&
                          int(t.endpoints) == scan.truth.endpoints &&
                          (JunctionsMayDiffer(shape) || int(t.junctions) == scan.truth.junctions);
          good += ok;
          if (verbose && !ok) {
            report(absl::StrCat("components ", t.components, " cycles ", t.cycles, " endpoints ",
                                t.endpoints, " junctions ", t.junctions, " (true: 1, ", scan.truth.cycles,
                                ", ", scan.truth.endpoints, ", ", scan.truth.junctions, ")"));
          }
        }
        good_total += good;
        per_shape[si] += good;
        runs += seeds;
        std::printf(" %d/%d |", good, seeds);
        std::fflush(stdout);
      }
      std::printf(" %s |\n", Percent(row_turns.turn_backs, row_turns.interior).c_str());
      all_turns.turn_backs += row_turns.turn_backs;
      all_turns.interior += row_turns.interior;
    }
    std::printf("| **all** |");
    for (int g : per_shape) std::printf(" %d/%d |", g, seeds * int(std::size(kConditions)));
    std::printf(" %s |\n", Percent(all_turns.turn_backs, all_turns.interior).c_str());
    std::printf("\nTotal: %d of %d runs with the true topology (%.0f%%), %llu points per scan; the skeleton "
                "turns back at %s of its interior nodes.\n",
                good_total, runs, 100.0 * good_total / runs, static_cast<unsigned long long>(points),
                Percent(all_turns.turn_backs, all_turns.interior).c_str());
  }
  return 0;
}
