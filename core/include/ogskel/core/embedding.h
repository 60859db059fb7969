// ogskel/core/embedding.h: from a reduced graph to the output skeleton: node
// positions, radii, weights, edges and the point labels (paper Sec. 2.3).
#pragma once

#include <array>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/octree.h"
#include "ogskel/core/octree_graph.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/reduction.h"
#include "ogskel/core/reeb_graph.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/working_points.h"

namespace ogskel {

class SurfaceSides;  // reeb_cleanup.h

struct EmbeddingOptions {
  // Beyond the paper: between two nodes, a node at the centroid of the samples
  // where their pieces meet. The centroids of two large neighbouring pieces
  // (a junction and the first piece of a limb) can be far apart, and the
  // straight edge between them may leave a concave part of the shape; through
  // the piece boundary it follows the shape. Its weight is 0 (it absorbs no
  // point). Valid: true / false.
  bool boundary_nodes = true;
  // Beyond the paper: a node at the point of its piece's bounding box that is
  // farthest from the surface while inside it (winding number, see
  // reeb_cleanup.h), instead of the centroid: the centroid of a thick,
  // irregular cross-section (a fist, a one-sided view's arc) need not lie on
  // the medial axis. Found on a 5^3 grid refined once; the node's radius is
  // then the distance to the nearest sample. Valid: true / false.
  bool medial_nodes = true;
  // Beyond the paper: an edge whose segment leaves the shape (the winding
  // number drops below 0.95 of its median at the nodes at one of nine test
  // points) is bent through the deepest point near its middle from which
  // both halves stay inside (or, when there is none, the deepest inside
  // point), up to 8 times over; the pipeline's junction-to-limb chords across
  // concave parts and one-sided views' arcs. Needs medial_nodes. Valid: true
  // / false.
  bool bend_edges = true;
  // Beyond the paper: a branch's last nodes whose inscribed ball is less than
  // half their piece's cross-section radius (caps and slivers of surface at
  // a limb's end, near the surface rather than on the axis) are trimmed, up
  // to one cross-section radius from the tip, so that the branch ends inside
  // the limb as the medial axis does; their points go to the next node
  // inwards. Branches are shortened, never removed. Needs medial_nodes.
  // Valid: true / false.
  bool trim_capped_tips = true;
  // Beyond the paper: a branch that folds back at its end (near the tip,
  // nodes that lie ahead of a node up to four further in by more than a
  // quarter of their cross-section radius: the medial points of a broad or
  // flat end's oblique first slabs, moved up the limb past its first whole
  // cross-sections) has those nodes trimmed, with every node before them,
  // after the capped tips are; the tip moves back by at most the new tip's
  // cross-section radius. Branches are shortened, never removed. Needs
  // medial_nodes. Valid: true / false.
  bool trim_folded_tips = true;
};

// EmbedReebGraph: one node per alive Reeb node at the point-weighted centroid
// of its samples (paper Eq. 3), radius = Spread of its samples; with
// labels, point_labels[i] = the node whose samples (or absorbed samples)
// include point i's sample, kNoNode for stray points and dropped components.
// `sides`: the run's inward normals and winding number, as far as an earlier
// stage (SimplifyLoops) computed them; null: computed here from `reeb` when
// needed. `node_of_reeb` (or null): per Reeb node id, the skeleton node that
// holds its samples (for a trimmed tip, the node inwards that took them),
// Skeleton::kNoNode for removed ids.
absl::StatusOr<Skeleton> EmbedReebGraph(PointCloudView cloud, const Octree& tree,
                                        const WorkingPoints& points, const NeighborGraph& graph,
                                        const ReebGraph& reeb, const EmbeddingOptions& options,
                                        bool compute_labels, RunControl* control,
                                        SurfaceSides* sides = nullptr,
                                        std::vector<std::uint32_t>* node_of_reeb = nullptr);

// EmbedReducedGraph (the paper's path): one node per reduced vertex at its
// weighted centroid (Eq. 3), radius = CellMoments::SpreadAcross, labels by
// leaf.
absl::StatusOr<Skeleton> EmbedReducedGraph(PointCloudView cloud, const Octree& tree,
                                           const ReducedGraph& reduced, bool compute_labels,
                                           RunControl* control);

}  // namespace ogskel
