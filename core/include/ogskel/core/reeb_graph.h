// ogskel/core/reeb_graph.h: the Reeb graph of geodesic distance over the
// neighbour graph, ogskel's reduction to a 1-D skeleton (beyond the paper).
//
// Why not the paper's E/V-pairs (reduction.h): on real shapes they merge along
// a branch as well as across it, and labels alone cannot tell the two apart
// (bench/RESULTS.md). Level sets of geodesic distance from an extremity cut
// every branch across: each connected piece of a slab of geodesic distance
// becomes one node, and pieces of neighbouring slabs that touch are joined
// (after Verroust & Lazarus 2000). Branches split and loops close where the
// level sets do, so limbs, junctions and tunnels of the shape appear whatever
// the point count.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/working_points.h"

namespace ogskel {

struct ReebGraphOptions {
  // Slab thickness in median spacings. Randomly sampled surfaces leave gaps of
  // up to about two spacings between neighbours; a thinner slab falls apart at
  // them into pieces that join again one slab later (a spurious loop). 3
  // removes almost all of these while resolving tunnels of about four
  // spacings. Valid: 1 .. 100.
  double slab_width = 3.0;
  // Where the slab boundaries fall, as a fraction of a slab: a sample at
  // geodesic distance d has level floor(d / slab + slab_phase), so the
  // boundaries lie at (k - slab_phase) slabs from the source. 0 starts the
  // first slab at the source; 1 gives the same pieces as 0, one level up.
  // Against a shape's features the phase is arbitrary: a tunnel or a limb
  // about one slab long comes and goes with it, and the realmesh suite
  // passes 63-67 of 77 at phases 1/3, 1/2 and 2/3 against 69 at 0
  // (bench/RESULTS.md). For checking how stable a skeleton is, not for
  // tuning. Valid: 0 .. 1.
  double slab_phase = 0.0;
  // Pieces of a slab are also joined through a sample of another slab lying
  // between two of its samples (p - r - q with |pq| >= straightness (|pr| +
  // |rq|)): the slab is broken there only because the level set wiggles, not
  // because the surface is. 0 disables. Valid: 0 .. 1.
  double gap_fill_straightness = 0.9;
  // Connected components of the neighbour graph holding less than this
  // fraction of the points (a cluster of stray points) get no nodes; the
  // heaviest component is always kept. Valid: 0 .. 1.
  double min_component_fraction = 0.01;
};

// ReebGraph: nodes are sets of samples (one slab piece each, until clean-up
// merges or splits them), with the slab index as level; edges join nodes
// whose samples are neighbours. Mutable: the clean-up passes (reeb_cleanup.h)
// merge, split and remove nodes; ids of removed nodes stay unused.
class ReebGraph {
 public:
  ReebGraph() = default;

  // `absorbed`: samples the node labels without placing it (see absorbed()).
  std::uint32_t AddNode(std::vector<std::uint32_t> members, std::int64_t level,
                        std::vector<std::uint32_t> absorbed = {});
  void AddEdge(std::uint32_t a, std::uint32_t b);
  void RemoveEdge(std::uint32_t a, std::uint32_t b);
  // Merge(a, b): b's samples and edges go to a; b is removed.
  void Merge(std::uint32_t a, std::uint32_t b);
  // Remove(v): v and its edges are removed; its samples go to `heir` (kNone:
  // to nobody) for the labels only (see absorbed()).
  void Remove(std::uint32_t v, std::uint32_t heir);
  // Unabsorb(v, samples): takes `samples` out of v's absorbed samples (a
  // removed branch that comes back as nodes of its own).
  void Unabsorb(std::uint32_t v, const std::vector<std::uint32_t>& samples);

  std::size_t capacity() const { return members_.size(); }
  bool alive(std::uint32_t v) const { return alive_[v] != 0; }
  const std::vector<std::uint32_t>& members(std::uint32_t v) const { return members_[v]; }
  const std::vector<std::uint32_t>& absorbed(std::uint32_t v) const { return absorbed_[v]; }
  const std::vector<std::uint32_t>& neighbors(std::uint32_t v) const { return adj_[v]; }
  std::int64_t level(std::uint32_t v) const { return level_[v]; }
  std::vector<std::uint32_t> Nodes() const;  // alive ids, ascending
  // From `tip` (a node of degree 1): the tip, the nodes of degree 2 after it
  // and the first node of another degree (a junction, or the other end of a
  // path), in that order.
  std::vector<std::uint32_t> Branch(std::uint32_t tip) const;

  // A loop (independent cycle) found by the upward sweep: `top` is its highest
  // node, `a` and `b` two of top's lower neighbours that were already
  // connected below it.
  struct Loop {
    std::uint32_t top, a, b;
  };
  // FindLoops: sweep nodes by (level, id) with disjoint sets; one Loop per
  // independent cycle (E - V + C of them). O(E log V).
  std::vector<Loop> FindLoops() const;
  // Path a .. b below loop.top that maximises its lowest level (ties: fewer
  // hops, then ids): the two branches of the loop down to where they split.
  // Empty when there is none.
  std::vector<std::uint32_t> LoopPath(const Loop& loop) const;

  static constexpr std::uint32_t kNone = 0xffffffffu;
  double slab = 1;  // slab thickness in input units
  double slab_phase = 0;  // ReebGraphOptions::slab_phase
  // Per sample: the geodesic distance whose slabs give the levels (a sample
  // at distance d has level floor(d / slab + slab_phase)); infinite for
  // samples in no node. RevealHiddenLoops (reeb_cleanup.h) reads where in its
  // slab a sample lies.
  std::vector<double> distance;
  // Tips of the branches PruneSpurs left for the skeleton-level test
  // (SpurOptions::defer_thin_limbs, reeb_cleanup.h), by node id.
  std::vector<std::uint32_t> deferred_tips;

 private:
  std::vector<std::vector<std::uint32_t>> members_;
  std::vector<std::vector<std::uint32_t>> absorbed_;
  std::vector<std::vector<std::uint32_t>> adj_;  // sorted
  std::vector<std::int64_t> level_;
  std::vector<char> alive_;
};

// BuildReebGraph: components of the neighbour graph; per kept component,
// geodesic distance (Dijkstra) from the sample farthest from its first sample
// (an extremity); slabs; their connected pieces. Deterministic (ties by id).
// O(E log S). Errors: InvalidArgument when no component is kept, Cancelled.
absl::StatusOr<ReebGraph> BuildReebGraph(const WorkingPoints& points, const NeighborGraph& graph,
                                         const ReebGraphOptions& options, RunControl* control);

}  // namespace ogskel
