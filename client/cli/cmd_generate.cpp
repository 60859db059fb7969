// ogskel generate SHAPE -o cloud.ply: a synthetic scan with known skeleton.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "commands.h"
#include "common.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"

namespace ogskel::cli {

const char kGenerateHelp[] =
    "Usage: ogskel generate SHAPE -o CLOUD [options]\n"
    "\n"
    "Writes a synthetic scan of a tube-like SHAPE with a known skeleton:\n"
    "  tube    straight tube (2 ends)         ring    torus (1 cycle)\n"
    "  y       three arms from one junction   genus2  two fused tori (2 cycles)\n"
    "  tree    trunk, branches and twigs (6 tips)\n"
    "  windows 2x2 window frame (4 cycles)    eight_bridge  two rings and a bar (2 cycles)\n"
    "  pretzel three fused tori (3 cycles)    tree3   3-level tree, short twigs (8 tips)\n"
    "  plate   plate with 3x3 holes (9 cycles)\n"
    "The format of CLOUD follows its extension (.ply .xyz .txt .csv .pcd .las).\n"
    "\n"
    "Options:\n"
    "  -o, --output FILE        the point cloud to write (required)\n"
    "  --points N               surface points (default 20000)\n"
    "  --radius R               tube radius (default 1); shapes are 10-20 radii long\n"
    "  --noise S                Gaussian noise, sigma relative to the radius (default 0)\n"
    "  --holes N                cut N random holes into the surface (default 0)\n"
    "  --hole-radius R          hole radius relative to the tube radius (default 1)\n"
    "  --outliers F             add F * points uniform stray points in the bounding box\n"
    "  --one-sided              keep only the side facing the scanner (single-station scan)\n"
    "  --view X,Y,Z             direction towards the scanner (default 0,0,1)\n"
    "  --density-gradient G     density varies by (1+G):1 along the shape (default 0)\n"
    "  --rotate                 apply a random rotation (from the seed)\n"
    "  --seed S                 random seed (default 1)\n"
    "  --truth FILE             also write the true skeleton (.json .ply .obj .swc)\n"
    "  --quiet                  no summary line on stderr\n"
    "  -h, --help               show this help\n";

Skeleton TruthToSkeleton(const synthetic::GroundTruth& truth) {
  Skeleton sk;
  double scale = 0;
  for (const auto& curve : truth.curves)
    for (const auto& p : curve) scale = std::max({scale, std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
  const double tol = 1e-9 * std::max(scale, 1.0);
  auto node_of = [&](const std::array<double, 3>& p) -> std::uint32_t {
    for (std::uint32_t i = 0; i < sk.nodes.size(); ++i) {
      const auto& q = sk.nodes[i].position;
      if (std::abs(p[0] - q[0]) <= tol && std::abs(p[1] - q[1]) <= tol &&
          std::abs(p[2] - q[2]) <= tol)
        return i;
    }
    SkeletonNode node;
    node.position = p;
    sk.nodes.push_back(node);
    return static_cast<std::uint32_t>(sk.nodes.size() - 1);
  };
  std::set<std::array<std::uint32_t, 2>> edges;
  for (const auto& curve : truth.curves) {
    std::uint32_t prev = Skeleton::kNoNode;
    for (const auto& p : curve) {
      const std::uint32_t cur = node_of(p);
      if (prev != Skeleton::kNoNode && prev != cur)
        edges.insert({std::min(prev, cur), std::max(prev, cur)});
      prev = cur;
    }
  }
  sk.edges.assign(edges.begin(), edges.end());
  const SkeletonTopology t = ComputeTopology(sk);
  sk.stats.skeleton_nodes = sk.nodes.size();
  sk.stats.skeleton_edges = sk.edges.size();
  sk.stats.components = t.components;
  sk.stats.cycles = t.cycles;
  return sk;
}

int RunGenerate(const std::vector<std::string>& argv) {
  constexpr const char* kCmd = "generate";
  Args args;
  int code = 0;
  if (!ParseCommandLine(kCmd,
                        {{"output", 'o', true},
                         {"points", 0, true},
                         {"radius", 0, true},
                         {"noise", 0, true},
                         {"holes", 0, true},
                         {"hole-radius", 0, true},
                         {"outliers", 0, true},
                         {"one-sided", 0, false},
                         {"view", 0, true},
                         {"density-gradient", 0, true},
                         {"rotate", 0, false},
                         {"seed", 0, true},
                         {"truth", 0, true},
                         {"quiet", 'q', false}},
                        argv, &args, &code))
    return code;
  if (args.Has("help")) {
    std::fputs(kGenerateHelp, stdout);
    return kExitOk;
  }
  if (args.positionals().empty())
    return UsageError(kCmd, "missing SHAPE (tube, ring, y, genus2, tree, windows, eight_bridge, "
                            "pretzel, tree3 or plate)");
  if (args.positionals().size() > 1)
    return UsageError(kCmd, absl::StrCat("unexpected argument '", args.positionals()[1], "'"));
  auto shape = synthetic::ParseShape(args.positionals()[0]);
  if (!shape.ok()) return UsageError(kCmd, shape.status());
  const auto output = args.Value("output");
  if (!output) return UsageError(kCmd, "missing -o CLOUD (the file to write)");
  if (!io::ParseCloudFormat(Extension(*output)).ok())
    return UsageError(kCmd, absl::StrCat("cannot tell the cloud format of '", *output,
                                         "' from its extension (use .ply .xyz .txt .csv .pcd .las)"));
  const auto truth_path = args.Value("truth");
  if (truth_path && !io::SkeletonFormatFromPath(*truth_path).ok())
    return UsageError(kCmd, absl::StrCat("cannot tell the skeleton format of '", *truth_path,
                                         "' from its extension (use .json .ply .obj .swc)"));

  synthetic::ScanOptions o;
  absl::Status bad;
  auto get_uint = [&](const char* name, std::uint64_t fallback, std::uint64_t lo, std::uint64_t hi) {
    auto v = args.GetUint(name, fallback, lo, hi);
    if (!v.ok() && bad.ok()) bad = v.status();
    return v.ok() ? *v : fallback;
  };
  auto get_double = [&](const char* name, double fallback, double lo, double hi) {
    auto v = args.GetDouble(name, fallback, lo, hi);
    if (!v.ok() && bad.ok()) bad = v.status();
    return v.ok() ? *v : fallback;
  };
  o.points = get_uint("points", o.points, 1, 500'000'000);
  o.radius = get_double("radius", o.radius, 1e-12, 1e12);
  o.noise = get_double("noise", 0, 0, 10);
  o.holes = static_cast<int>(get_uint("holes", 0, 0, 100000));
  o.hole_radius = get_double("hole-radius", o.hole_radius, 0, 1000);
  o.outliers = get_double("outliers", 0, 0, 100);
  o.density_gradient = get_double("density-gradient", 0, 0, 1000);
  o.seed = get_uint("seed", o.seed, 0, UINT64_MAX);
  o.one_sided = args.Has("one-sided");
  o.random_rotation = args.Has("rotate");
  if (!bad.ok()) return UsageError(kCmd, bad);
  if (auto view = args.Value("view")) {
    std::vector<std::string> parts = absl::StrSplit(*view, ',');
    bool ok = parts.size() == 3;
    for (int a = 0; ok && a < 3; ++a) {
      auto v = ParseDouble(parts[a]);
      ok = v.has_value();
      if (ok) o.view_direction[a] = *v;
    }
    if (!ok || std::hypot(o.view_direction[0], o.view_direction[1], o.view_direction[2]) == 0)
      return UsageError(kCmd, absl::StrCat("invalid --view '", *view, "' (expected X,Y,Z, not all 0)"));
    if (!o.one_sided) return UsageError(kCmd, "--view needs --one-sided");
  }

  const synthetic::Scan scan = synthetic::GenerateScan(*shape, o);
  const PointCloudView view{scan.xyz.data(), scan.xyz.size() / 3};
  if (absl::Status s = io::WritePointCloud(*output, view); !s.ok())
    return Failure(FileError(*output, s));
  if (truth_path) {
    if (absl::Status s = io::WriteSkeleton(*truth_path, TruthToSkeleton(scan.truth)); !s.ok())
      return Failure(FileError(*truth_path, s));
  }
  if (!args.Has("quiet"))
    std::fprintf(stderr, "%s: %s, %zu points%s\n", output->c_str(),
                 std::string(synthetic::ShapeName(*shape)).c_str(), view.size,
                 truth_path ? absl::StrCat(", truth -> ", *truth_path).c_str() : "");
  return kExitOk;
}

}  // namespace ogskel::cli
