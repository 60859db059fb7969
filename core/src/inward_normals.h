// Private: a consistent inward unit normal at every kept sample, from the
// samples alone (used by the winding number, winding.h).
#pragma once

#include <vector>

#include "geometry.h"
#include "ogskel/core/neighbor_graph.h"
#include "ogskel/core/reeb_graph.h"
#include "ogskel/core/working_points.h"

namespace ogskel {

// TangentNormals: NeighborGraph::normal for every kept sample of `graph`
// (its other fields filled).
std::vector<geometry::Vec3> TangentNormals(const WorkingPoints& points, const NeighborGraph& graph);

// InwardNormals: the least-variance direction of each sample's neighbourhood
// (the sample and its neighbour-graph neighbours; NeighborGraph::normal, or
// TangentNormals when the graph has none), for the samples of the Reeb
// pieces, oriented consistently over the neighbour graph and turned inwards.
//
// Orientation follows Hoppe et al. 1992 (Surface reconstruction from
// unorganized points, Sec. 3.3): a minimum spanning tree of the neighbour
// graph, cheapest where neighbouring normals are parallel and the edge lies in
// both tangent planes, is walked from its root and each normal flipped to
// agree with its parent's. Edges across a narrow gap (two sides of a fold,
// tubes touching) run along the normals and so come last. Each tree then
// takes the sign that most of its normals agree with when turned towards the
// centroid of their Reeb piece: a cross-section's centroid is inside, except
// where a piece bends around a concave part or is a one-sided view's arc,
// and those are outvoted by the rest of the tree instead of each getting its
// own wrong sign.
//
// Samples with fewer than two neighbours, and strays, get (0, 0, 0).
std::vector<geometry::Vec3> InwardNormals(const WorkingPoints& points, const NeighborGraph& graph,
                                          const ReebGraph& reeb);

}  // namespace ogskel
