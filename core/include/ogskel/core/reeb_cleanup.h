// ogskel/core/reeb_cleanup.h: the clean-up passes over the Reeb graph (beyond
// the paper), in the order skeletonize() runs them.
//
// A scan differs from its shape where two parts touch (a kiss), where the
// surface is missing (holes, one-sided views, the random gaps of sampling) and
// where noise raises small bumps. Each pass below removes one kind of
// difference; the tests in tests/core/reeb_cleanup_test.cpp show each on a tiny
// graph.
#pragma once

#include <array>
#include <vector>

#include "absl/status/status.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/reeb_graph.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/working_points.h"

namespace ogskel {

// Which side of the scanned surface is inside, shared by the stages of one
// run (private to the core: Skeletonize makes one).
class SurfaceSides;

// Two tubes touching side by side (the knees of a standing animal) join in the
// scan although the shape has no loop there. The loop then closes through a
// short chain of pieces that hold both tubes' cross-sections, pinched where
// they touch, with two tubes entering and two leaving (an X). SplitKisses
// splits such a chain into one chain per tube, assigning each sample to the
// nearer of the two tubes' straight axes or to the tube that reaches it first
// along the neighbour graph (tubes that bend where they touch), whichever
// leaves the less pinched halves.
struct KissOptions {
  bool enabled = true;
  // A piece is pinched when the distance from its centroid to its nearest
  // sample is below this fraction of its RMS radius (a ring: about 1; two
  // touching rings: near 0). Valid: 0 .. 1.
  double pinch_ratio = 0.3;
  // Each half of a split piece must be at least this far from pinched, and
  // less pinched than the piece (by 10%), or the split is not made. Valid:
  // 0 .. 1.
  double half_ratio = 0.05;
  // Longest chain of touching pieces that is split. Valid: 1 .. 64.
  int max_chain = 8;
};
absl::Status SplitKisses(const WorkingPoints& points, const NeighborGraph& graph,
                         const KissOptions& options, ReebGraph* reeb, RunControl* control);

// A loop of the Reeb graph is a tunnel of the shape only when the space its two
// branches enclose is empty. SimplifyLoops merges the branches of every other
// loop, level by level:
//  - loops around a gap narrower than min_width spacings (sampling gaps, not
//    tunnels the data can resolve), or whose widest gap lies between two
//    scraps (pieces of fewer than 16 samples: a claw's tip, a one-sided
//    view's silhouette), which no cross-section of a tunnel is, or with a
//    branch that is scraps all along (a thread where the scan thins out);
//  - loops whose branches enclose the inside of the shape (a hole in the
//    surface, a one-sided view): the generalized winding number (Jacobson et
//    al. 2013) of the sampled surface, with normals pointing to their piece's
//    centroid, exceeds inside_winding all along the segment between the two
//    branches;
//  - in a closed scan, loops whose two branches face each other more than
//    facing_arcs (each one's mean inward normal, towards the other): two arcs
//    of one cross-section cut by a hole in the surface, where the hole is so
//    wide that the segment between them looks out through it;
//  - in a closed scan, with whole_branches, loops where no level has both
//    branches at least half a ring (a piece's mean inward normal shorter
//    than 2 / pi): the sides of an opening in the scan all along the loop,
//    such as the band two scanner views leave unseen, whose arcs can lie far
//    apart with the outside between them. A tunnel's branches are whole
//    cross-sections wherever the scan has not lost part of them.
// Branches are merged only when the merged piece is one cross-section (a
// least-squares circle fits it within coherence_residual), so two separate
// tubes are never fused into one.
struct LoopOptions {
  // Valid: 0 .. 100 (median spacings).
  double min_width = 2.5;
  // Winding number above which a point counts as inside the shape: 1 inside a
  // closed scan, about 0.5 inside a one-sided one, 0 outside. Valid: 0 .. 1.
  double inside_winding = 0.3;
  // Valid: 0 .. 10.
  double coherence_residual = 0.3;
  // Two arcs of one cross-section face each other with 0.3-0.95 (a half
  // ring: 2 / pi), the branches of the suites' tunnels at most 0.14 (whole
  // rings: 0). Valid: 0 .. 1; 1 turns the test off.
  double facing_arcs = 0.25;
  // Beyond the paper: RevealHiddenLoops runs (below). On realmesh.py's twelve
  // samplings (three seeds x four slab phases) 779 of 924 cases pass against
  // 775 without it: 4 of the elephant's loops gained, none lost
  // (bench/RESULTS.md).
  bool reveal_hidden = true;
  // Beyond the paper: the whole-branch test (above). On
  // bench/realmesh_more.py's scans 63 of 77 cases pass against 61 without it
  // (the dinosaur from two views and the fist from two noisy views lose
  // their false loops); on realmesh.py's twelve samplings 781 of 924 against
  // 779, none lost; bench/topology_eval unchanged (bench/RESULTS.md).
  bool whole_branches = true;
};
// `sides`: the run's inward normals and winding number (Skeletonize's,
// shared with EmbedReebGraph), computed there on first use (only when the
// graph has a loop); null: computed for this pass alone.
absl::Status SimplifyLoops(const WorkingPoints& points, const NeighborGraph& graph,
                           const LoopOptions& options, ReebGraph* reeb, RunControl* control,
                           SurfaceSides* sides = nullptr);

// A tunnel whose extent along the geodesic distance is under about a slab,
// however wide it is across, lies inside one slab piece, and the Reeb graph
// has no loop for it: the piece holds both of its sides, joined where the
// tunnel ends (realmesh's elephant under noise: the wider of the two handles
// by its trunk has its branches apart at one level of the clean scan, and at
// none of the noisy one, whose slabs are a fifth thicker). RevealHiddenLoops
// looks at each piece by the halves of its slab. Where one half is one part
// and the other half two parts of at least 16 samples each, both reaching
// the same piece beyond that half, the two parts go round a hole inside the
// piece. When that hole passes SimplifyLoops' tests for a tunnel (wider than
// min_width spacings, outside the shape by the winding number) and both
// parts are whole cross-sections (each one's mean inward normal shorter than
// a half ring's, 2 / pi, and the two not facing one way by more than
// facing_arcs), the two parts become nodes of their own at the piece's level,
// between the rest of the piece and the piece beyond: exactly one more loop.
// Closed scans only (SimplifyLoops' `closed` of at least 0.9): in a one-sided
// view every cross-section is open, and its halves' parts are arcs. Runs
// after SimplifyLoops, which would judge the new loop by same-level pairs
// that do not exist here. `sides`: the run's normals when SimplifyLoops
// computed them; otherwise the pass computes its own (only when a piece has
// two such parts wide enough apart), so that a piece left whole changes
// nothing downstream. No-op when options.reveal_hidden is false;
// InvalidArgument when the Reeb graph has no geodesic distances.
absl::Status RevealHiddenLoops(const WorkingPoints& points, const NeighborGraph& graph,
                               const LoopOptions& options, ReebGraph* reeb, RunControl* control,
                               SurfaceSides* sides = nullptr);

// A hole in the scan that cuts a limb all the way round, or a gap of missing
// data, leaves a piece of the shape as its own component. BridgeGaps joins
// each component to the rest by an edge between the nodes holding the closest
// pair of samples, nearest first, when that gap is at most max_gap median
// spacings or max_gap_radii times the cross-section radius (the samples'
// spread) of the wider of the two nodes (Kruskal order: the result does not
// depend on component order). Both 0 disable the pass.
struct BridgeOptions {
  // Valid: 0 .. 1000.
  double max_gap = 12.0;
  // Valid: 0 .. 100.
  double max_gap_radii = 4.0;
};
absl::Status BridgeGaps(const WorkingPoints& points, const NeighborGraph& graph,
                        const BridgeOptions& options, ReebGraph* reeb, RunControl* control);

// A bump of noise or a few stray points near the surface gives a short branch.
// PruneSpurs removes branches from a junction to a tip that span fewer than
// min_slabs slabs (unless the tip is a cross-section of at least 16 samples
// standing out of the junction's radius by more than its own radius: a short
// limb), or whose tip lies within min_reach times the junction's radius of
// the junction's centre (inside the parent's body: a bump, not a limb),
// repeatedly. Their points are labelled with the junction.
// PruneSkeletonSpurs (skeleton_spurs.h) applies min_reach once more after the
// embedding.
struct SpurOptions {
  // Valid: 0 .. 100.
  double min_slabs = 2.0;
  // Valid: 0 .. 100.
  double min_reach = 1.0;
  // Beyond the paper: a branch these tests would prune is left for the
  // skeleton-level test instead when it may be a thin limb off a thick body:
  // its tip is a cross-section (16 samples or more), the junction piece's
  // spread is at least twice the tip's, and the tip is not its component's
  // first piece (the cap around the geodesic source, which starts every
  // level set). There the junction piece's spread overstates how far the
  // junction reaches (a fist's cross-section next to its thumb), while the
  // skeleton's inscribed radius does not. PruneSpurs counts the branch as
  // removed for its other decisions, then puts it back and lists its tip in
  // ReebGraph::deferred_tips; PruneSkeletonSpurs keeps it only when it
  // stands out of the junction's ball by its own radius and by its own width.
  // Nothing is deferred when min_reach is 0 (that turns PruneSkeletonSpurs
  // off). Valid: true / false.
  bool defer_thin_limbs = true;
};
absl::Status PruneSpurs(const WorkingPoints& points, const SpurOptions& options, ReebGraph* reeb,
                        RunControl* control);

}  // namespace ogskel
