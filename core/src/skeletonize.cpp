#include "ogskel/core/skeletonize.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ogskel/core/reduction.h"
#include "ogskel/core/skeleton_spurs.h"
#include "surface_sides.h"

namespace ogskel {
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A bound or value as the user would write it: whole numbers in full
// (2^24 is 16777216, not 1.67772e+07), others as StrCat prints them.
std::string Number(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return absl::StrCat(static_cast<long long>(v));
  return absl::StrCat(v);
}

absl::Status Range(const char* name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be in [", Number(lo), ", ", Number(hi), "], got ", Number(v)));
  }
  return absl::OkStatus();
}

// A factor where 0 turns its test off: 0, or in [lo, hi] (Range's message).
absl::Status OffOrRange(const char* name, double v, double lo, double hi) {
  return v == 0 ? absl::OkStatus() : Range(name, v, lo, hi);
}

// The paper's method (raw): octree, octree graph (Eq. 2.2), E/V reduction,
// weighted centroids.
absl::StatusOr<Skeleton> RunPaper(PointCloudView cloud, const SkeletonizeOptions& options,
                                  RunControl* control, SkeletonStats& stats) {
  auto t = Clock::now();
  auto tree = BuildOctree(cloud, options.octree, control);
  if (!tree.ok()) return tree.status();
  stats.max_points_per_leaf = EffectiveMaxPointsPerLeaf(options.octree, cloud.size);
  stats.octree_depth = tree->deepest;
  stats.leaves = tree->leaves.size();
  stats.seconds_octree = SecondsSince(t);
  if (control) control->Report(Phase::kOctree, 1);

  t = Clock::now();
  auto graph = BuildOctreeGraph(*tree, cloud, options.octree_graph, control);
  if (!graph.ok()) return graph.status();
  stats.graph_vertices = graph->moments.size();
  stats.graph_edges = graph->edges.size();
  stats.candidate_edges = graph->candidate_edges;
  stats.seconds_graph = SecondsSince(t);
  if (control) control->Report(Phase::kGraph, 1);

  t = Clock::now();
  auto reduced = ReduceGraph(*graph, ReductionOptions{}, control);
  if (!reduced.ok()) return reduced.status();
  stats.reduced_vertices = reduced->moments.size();
  stats.reduced_edges = reduced->edges.size();
  stats.e_merges = reduced->e_merges;
  stats.v_merges = reduced->v_merges;
  stats.seconds_reduce = SecondsSince(t);
  if (control) control->Report(Phase::kReduce, 1);

  t = Clock::now();
  auto skeleton = EmbedReducedGraph(cloud, *tree, *reduced, options.compute_labels, control);
  stats.seconds_refine = SecondsSince(t);
  return skeleton;
}

// The default pipeline: working points, neighbour graph, Reeb graph,
// clean-up, embedding.
absl::StatusOr<Skeleton> RunReeb(PointCloudView cloud, const SkeletonizeOptions& options,
                                 RunControl* control, SkeletonStats& stats) {
  auto t = Clock::now();
  // The octree only sorts the points (one leaf: K = N).
  OctreeOptions sort_only;
  sort_only.max_points_per_leaf = static_cast<std::uint32_t>(std::max<std::size_t>(1, cloud.size));
  auto tree = BuildOctree(cloud, sort_only, control);
  if (!tree.ok()) return tree.status();
  auto points = SampleCloud(*tree, cloud, options.sampling, control);
  if (!points.ok()) return points.status();
  stats.octree_depth = static_cast<std::uint32_t>(points->depth);
  stats.seconds_octree = SecondsSince(t);
  if (control) control->Report(Phase::kOctree, 1);

  t = Clock::now();
  auto graph = BuildNeighborGraph(*points, options.neighbors, control);
  if (!graph.ok()) return graph.status();
  stats.graph_vertices = points->size();
  stats.graph_edges = graph->neighbor.size() / 2;
  for (std::size_t s = 0; s < points->size(); ++s) {
    if (graph->stray[s]) stats.stray_points += static_cast<std::uint64_t>(points->weight[s]);
  }
  stats.seconds_graph = SecondsSince(t);
  if (control) control->Report(Phase::kGraph, 1);

  t = Clock::now();
  auto reeb = BuildReebGraph(*points, *graph, options.reeb, control);
  if (!reeb.ok()) return reeb.status();
  if (control) control->Report(Phase::kReduce, 0.3);
  if (absl::Status s = SplitKisses(*points, *graph, options.kisses, &*reeb, control); !s.ok()) return s;
  // Inward normals and the winding number: computed by SimplifyLoops when the
  // graph has loops, and then taken by the embedding as they are (computing
  // the normals again on the cleaned-up graph cost about 5 % of the run on
  // the 1M dragon, building the winding number again about 2 %).
  SurfaceSides sides(*points, *graph);
  if (absl::Status s = SimplifyLoops(*points, *graph, options.loops, &*reeb, control, &sides); !s.ok()) return s;
  if (absl::Status s = RevealHiddenLoops(*points, *graph, options.loops, &*reeb, control, &sides); !s.ok()) {
    return s;
  }
  if (absl::Status s = BridgeGaps(*points, *graph, options.bridges, &*reeb, control); !s.ok()) return s;
  if (absl::Status s = PruneSpurs(*points, options.spurs, &*reeb, control); !s.ok()) return s;
  stats.reduced_vertices = reeb->Nodes().size();
  for (std::uint32_t v : reeb->Nodes()) stats.reduced_edges += reeb->neighbors(v).size();
  stats.reduced_edges /= 2;
  stats.seconds_reduce = SecondsSince(t);
  if (control) control->Report(Phase::kReduce, 1);

  t = Clock::now();
  std::vector<std::uint32_t> node_of_reeb;
  auto skeleton = EmbedReebGraph(cloud, *tree, *points, *graph, *reeb, options.embedding,
                                 options.compute_labels, control, &sides, &node_of_reeb);
  if (skeleton.ok()) {
    // node_of_reeb is kNoNode for removed ids.
    std::vector<std::uint32_t> deferred_tips;
    for (std::uint32_t v : reeb->deferred_tips) {
      if (node_of_reeb[v] != Skeleton::kNoNode) deferred_tips.push_back(node_of_reeb[v]);
    }
    PruneSkeletonSpurs(options.spurs, &*skeleton, deferred_tips);
  }
  stats.seconds_refine = SecondsSince(t);
  return skeleton;
}

}  // namespace

absl::Status ValidateOptions(const SkeletonizeOptions& o) {
  if (o.octree.max_points_per_leaf > (1u << 31)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "octree.max_points_per_leaf (K) must be 0 (automatic) or 1 .. 2^31, got ",
        o.octree.max_points_per_leaf));
  }
  if (o.octree.max_depth < 1 || o.octree.max_depth > kMaxOctreeDepth) {
    return absl::InvalidArgumentError(
        absl::StrCat("octree.max_depth must be 1 .. ", kMaxOctreeDepth, ", got ", o.octree.max_depth));
  }
  const absl::Status checks[] = {
      Range("octree_graph.degenerate_floor", o.octree_graph.degenerate_floor, 0, 1),
      Range("sampling.max_working_points", o.sampling.max_working_points, 64, 1 << 24),
      Range("sampling.reduced_working_points", o.sampling.reduced_working_points, 64, 1 << 24),
      Range("neighbors.spacing_neighbors", o.neighbors.spacing_neighbors, 2, 32),
      Range("neighbors.edge_radius", o.neighbors.edge_radius, 0.5, 4),
      OffOrRange("neighbors.stray_factor", o.neighbors.stray_factor, 1.5, 100),
      OffOrRange("neighbors.local_stray_factor", o.neighbors.local_stray_factor, 1.5, 100),
      Range("reeb.slab_width", o.reeb.slab_width, 1, 100),
      Range("reeb.slab_phase", o.reeb.slab_phase, 0, 1),
      Range("reeb.gap_fill_straightness", o.reeb.gap_fill_straightness, 0, 1),
      Range("reeb.min_component_fraction", o.reeb.min_component_fraction, 0, 1),
      Range("kisses.pinch_ratio", o.kisses.pinch_ratio, 0, 1),
      Range("kisses.half_ratio", o.kisses.half_ratio, 0, 1),
      Range("kisses.max_chain", o.kisses.max_chain, 1, 64),
      Range("loops.min_width", o.loops.min_width, 0, 100),
      Range("loops.inside_winding", o.loops.inside_winding, 0, 1),
      Range("loops.coherence_residual", o.loops.coherence_residual, 0, 10),
      Range("loops.facing_arcs", o.loops.facing_arcs, 0, 1),
      Range("bridges.max_gap", o.bridges.max_gap, 0, 1000),
      Range("bridges.max_gap_radii", o.bridges.max_gap_radii, 0, 100),
      Range("spurs.min_slabs", o.spurs.min_slabs, 0, 100),
      Range("spurs.min_reach", o.spurs.min_reach, 0, 100),
  };
  for (const absl::Status& s : checks) {
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::StatusOr<Skeleton> skeletonize(PointCloudView cloud, const SkeletonizeOptions& options,
                                     RunControl* control) {
  const auto start = Clock::now();
  if (absl::Status s = ValidateOptions(options); !s.ok()) return s;
  if (absl::Status s = ValidatePointCloud(cloud); !s.ok()) return s;
  SkeletonStats stats;
  stats.points = cloud.size;
  stats.seconds_validate = SecondsSince(start);
  if (control) control->Report(Phase::kValidate, 1);

  auto skeleton = options.raw ? RunPaper(cloud, options, control, stats)
                              : RunReeb(cloud, options, control, stats);
  if (!skeleton.ok()) return skeleton.status();
  if (control) control->Report(Phase::kRefine, 1);
  const SkeletonTopology topo = ComputeTopology(*skeleton);
  stats.skeleton_nodes = skeleton->nodes.size();
  stats.skeleton_edges = skeleton->edges.size();
  stats.components = topo.components;
  stats.cycles = topo.cycles;
  stats.seconds_total = SecondsSince(start);
  skeleton->stats = stats;
  return skeleton;
}

}  // namespace ogskel
