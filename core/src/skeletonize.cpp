#include "ogskel/core/skeletonize.h"

#include <algorithm>
#include <chrono>
#include <vector>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/octree_graph.h"
#include "ogskel/core/outlier_filter.h"
#include "ogskel/core/reduction.h"
#include "ogskel/core/slab_reduction.h"
#include "refine.h"

namespace ogskel {
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

absl::Status ValidateOptions(const SkeletonizeOptions& o) {
  if (o.max_points_per_leaf > (1u << 31)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_points_per_leaf (K) must be 0 (automatic) or 1 .. 2^31, got ", o.max_points_per_leaf));
  }
  if (o.max_depth < 1 || o.max_depth > kMaxOctreeDepth) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_depth must be 1 .. ", kMaxOctreeDepth, ", got ", o.max_depth));
  }
  auto range = [](const char* name, double v, double lo, double hi) -> absl::Status {
    if (!(v >= lo && v <= hi)) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be in [", lo, ", ", hi, "], got ", v));
    }
    return absl::OkStatus();
  };
  if (auto s = range("degenerate_floor", o.degenerate_floor, 0, 1); !s.ok()) return s;
  if (auto s = range("slab_width", o.slab_width, 0.25, 100); !s.ok()) return s;
  if (auto s = range("local_slab_width", o.local_slab_width, 0, 100); !s.ok()) return s;
  if (auto s = range("spur_length", o.spur_length, 0, 1e6); !s.ok()) return s;
  if (auto s = range("spur_min_weight", o.spur_min_weight, 0, 1); !s.ok()) return s;
  if (auto s = range("min_component_fraction", o.min_component_fraction, 0, 1); !s.ok()) return s;
  if (auto s = range("bridge_gap", o.bridge_gap, 0, 100); !s.ok()) return s;
  if (auto s = range("node_spacing", o.node_spacing, 0, 1e6); !s.ok()) return s;
  if (auto s = range("long_edge_factor", o.long_edge_factor, 0, 1e6); !s.ok()) return s;
  if (auto s = range("loop_collapse", o.loop_collapse, 0, 1e6); !s.ok()) return s;
  if (o.smoothing_iterations < 0 || o.smoothing_iterations > 1000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "smoothing_iterations must be 0 .. 1000, got ", o.smoothing_iterations));
  }
  return absl::OkStatus();
}

std::uint32_t DefaultMaxPointsPerLeaf(std::size_t n) {
  // Paper Sec. 2.1: K = sqrt(N) minimises N^2/K + K N.
  auto k = static_cast<std::uint32_t>(std::ceil(std::sqrt(double(n))));
  return std::max<std::uint32_t>(1, k);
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

  auto t = Clock::now();
  OctreeOptions octree_options;
  octree_options.max_points_per_leaf = options.max_points_per_leaf != 0
                                           ? options.max_points_per_leaf
                                           : DefaultMaxPointsPerLeaf(cloud.size);
  octree_options.max_depth = options.max_depth;
  auto tree = BuildOctree(cloud, octree_options, control);
  if (!tree.ok()) return tree.status();

  // Stray points (beyond the paper): find them on the first octree, then
  // build the octree again without them, so that neither the bounding cube
  // nor the leaves are shaped by points in the air. The cloud is not copied:
  // the second octree leaves the flagged points out, and so they get no label.
  if (!options.raw && options.remove_stray_points) {
    const std::uint32_t min_neighbors =
        options.stray_min_neighbors != 0 ? options.stray_min_neighbors
                                         : std::max<std::uint32_t>(4, octree_options.max_points_per_leaf / 8);
    auto stray = FindStrayPoints(*tree, cloud, min_neighbors, control);
    if (!stray.ok()) return stray.status();
    const std::size_t strays = std::count(stray->begin(), stray->end(), 1);
    if (strays > 0 && strays < cloud.size) {
      stats.stray_points = strays;
      *tree = Octree{};  // release the first octree before building the second
      tree = BuildOctree(cloud, octree_options, control, &*stray);
      if (!tree.ok()) return tree.status();
    }
  }
  stats.max_points_per_leaf = octree_options.max_points_per_leaf;
  stats.octree_depth = tree->deepest;
  stats.leaves = tree->leaves.size();
  stats.seconds_octree = SecondsSince(t);
  if (control) control->Report(Phase::kOctree, 1);

  t = Clock::now();
  GraphOptions graph_options;
  graph_options.degenerate_floor = options.degenerate_floor;
  graph_options.diagonal_edges = !options.raw && options.reduction == SkeletonizeOptions::Reduction::kGeodesicSlabs;
  auto graph = BuildOctreeGraph(*tree, cloud, graph_options, control);
  if (!graph.ok()) return graph.status();
  stats.graph_vertices = graph->moments.size();
  stats.graph_edges = graph->edges.size();
  stats.candidate_edges = graph->candidate_edges;
  stats.seconds_graph = SecondsSince(t);
  if (control) control->Report(Phase::kGraph, 1);

  t = Clock::now();
  const bool paper_reduction =
      options.raw || options.reduction == SkeletonizeOptions::Reduction::kEVPairs;
  absl::StatusOr<ReducedGraph> reduced;
  if (paper_reduction) {
    reduced = ReduceGraph(*graph, ReductionOptions{}, control);
  } else {
    SlabOptions slab_options;
    slab_options.slab_width = options.slab_width;
    slab_options.local_slab_width = options.local_slab_width;
    reduced = ReduceBySlabs(*graph, slab_options, control);
  }
  if (!reduced.ok()) return reduced.status();
  stats.reduced_vertices = reduced->moments.size();
  stats.reduced_edges = reduced->edges.size();
  stats.e_merges = reduced->e_merges;
  stats.v_merges = reduced->v_merges;
  stats.seconds_reduce = SecondsSince(t);
  if (control) control->Report(Phase::kReduce, 1);

  t = Clock::now();
  auto skeleton = RefineSkeleton(cloud, *tree, *graph, *reduced, options, control);
  if (!skeleton.ok()) return skeleton.status();
  stats.seconds_refine = SecondsSince(t);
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
