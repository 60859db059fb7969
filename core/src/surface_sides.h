// Private: which side of the scanned surface is inside, computed once per run
// and shared by the stages that ask (SimplifyLoops, EmbedReebGraph).
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "geometry.h"
#include "inward_normals.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/reeb_graph.h"
#include "ogskel/core/working_points.h"
#include "winding.h"

namespace ogskel {

// The samples' inward normals and the winding number built on them, each
// computed on first use. Both depend only on the samples and the neighbour
// graph (and, for the normals' signs, on the Reeb pieces of the stage that
// first asks), which later stages do not change: building the winding number
// again in the embedding cost about 2 % of the run on the 1M dragon.
class SurfaceSides {
 public:
  SurfaceSides(const WorkingPoints& points, const NeighborGraph& graph) : points_(points), graph_(graph) {}
  // With inward normals already known (one per sample).
  SurfaceSides(const WorkingPoints& points, const NeighborGraph& graph, std::vector<geometry::Vec3> inward)
      : points_(points), graph_(graph), inward_(std::move(inward)) {}
  // The winding number keeps a reference to the normals: neither moves.
  SurfaceSides(const SurfaceSides&) = delete;
  SurfaceSides& operator=(const SurfaceSides&) = delete;

  // The inward normals (InwardNormals), oriented with `reeb`'s pieces on the
  // first call; later calls return them as they are.
  const std::vector<geometry::Vec3>& Inward(const ReebGraph& reeb) {
    if (!inward_) inward_ = InwardNormals(points_, graph_, reeb);
    return *inward_;
  }

  // Whether the normals have been computed or given.
  bool has_inward() const { return inward_.has_value(); }

  // The winding number of the samples with those normals.
  const WindingNumber& Winding(const ReebGraph& reeb) {
    if (!winding_) winding_.emplace(points_, graph_, Inward(reeb));
    return *winding_;
  }

 private:
  const WorkingPoints& points_;
  const NeighborGraph& graph_;
  std::optional<std::vector<geometry::Vec3>> inward_;
  std::optional<WindingNumber> winding_;
};

}  // namespace ogskel
