// ogskel/formats/skeleton_io.h: writing (and reading back) skeleton graphs.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "ogskel/core/skeleton.h"

namespace ogskel::io {

enum class SkeletonFormat {
  kAuto,  // from the extension
  kJson,  // {"format": "ogskel-skeleton", "version": 1, "nodes": [...], "edges": [...], "stats": {...}}
  kPly,   // element vertex (x y z weight radius) + element edge (vertex1 vertex2)
  kObj,   // `v x y z` and `l a b` lines (1-based)
  kSwc,   // neuron SWC: a spanning forest; cycle-closing edges are dropped and listed in comments
};

// The formats in detail (all doubles are written with the shortest text that
// reads back to the same value, so positions round-trip exactly):
//  JSON {"format": "ogskel-skeleton", "version": 1,
//        "nodes": [{"id": 0, "position": [x, y, z], "weight": w, "radius": r}, ...],
//        "edges": [[a, b], ...],
//        "stats": {"points": ..., "max_points_per_leaf": ..., ... every
//                  SkeletonStats count under its C++ name ...}}
//       Timings (seconds_*) are not written, so the file is the same byte
//       for byte for the same cloud and options; the reader still accepts
//       them.
//       Non-finite doubles are written as null and read back as NaN. The
//       reader is strict JSON (RFC 8259), requires format/version/nodes/edges,
//       checks "id" equals the node's index when present, ignores unknown keys,
//       and restores the stats. Version > 1 is Unimplemented.
//  PLY  ascii; element vertex (double x y z weight radius), element edge
//       (int vertex1 vertex2). The reader takes any PLY encoding and type;
//       weight, radius and the edge element are optional.
//  OBJ  a "# ogskel skeleton: N nodes, M edges" comment, `v x y z` per node,
//       `l a b` per edge (1-based). The reader also takes polylines
//       `l a b c`, negative indices and `v/vt` pairs, and ignores other
//       statements. No weight or radius (read back as 0).
//  SWC  `id type x y z radius parent`, as NeuroM, MorphIO and navis read
//       it. SWC holds trees only, so the writer keeps a breadth-first
//       spanning forest (from the lowest-index node of each component,
//       neighbours in increasing index order): one root (parent -1) per
//       component, lines in BFS order, ids 1..n ascending in line order, so
//       every parent precedes its children. Type 3 (dendrite) on every line
//       (positive, and no soma: a soma per component would be several
//       somata). Radius is the node's radius. Each edge not in the forest
//       (one per independent cycle) is a comment `# cycle-edge a b` (SWC
//       ids), and `# node-index i1 i2 ...` gives the skeleton's node index
//       (the JSON/PLY/OBJ order and the `--labels` values) of ids 1, 2, ....
//       The reader turns those comments back into edges and that order, so
//       ogskel's own SWC round-trips the whole graph; other tools see only
//       the forest. Foreign SWC files are numbered in increasing id order.
//       No weight (0).
// Edges read back are normalised: each once, a < b, sorted; self-loops and
// indices beyond the nodes are InvalidArgument naming the file.

absl::StatusOr<SkeletonFormat> ParseSkeletonFormat(std::string_view name);
std::string_view SkeletonFormatName(SkeletonFormat format);
// SkeletonFormatFromPath picks the format from the extension (.json .ply .obj .swc).
absl::StatusOr<SkeletonFormat> SkeletonFormatFromPath(std::string_view path);

// SerializeSkeleton normalises the edges first (a < b, sorted, once each);
// InvalidArgument for an edge naming a missing node or joining a node to
// itself.
absl::StatusOr<std::string> SerializeSkeleton(const Skeleton& skeleton, SkeletonFormat format);
absl::Status WriteSkeleton(const std::string& path, const Skeleton& skeleton,
                           SkeletonFormat format = SkeletonFormat::kAuto);

// Reading back (for `ogskel render` and round-trip tests). Stats are restored
// from JSON only; SWC gives the spanning forest written plus the edges listed
// in its cycle comments. kAuto: "ply" magic -> PLY, a leading '{' -> JSON,
// else the extension. Errors name `name` (or the path); ReadSkeleton gives
// NotFound with the path for a missing file. Never crashes on arbitrary bytes.
absl::StatusOr<Skeleton> ParseSkeleton(std::string_view bytes, SkeletonFormat format,
                                       std::string_view name);
absl::StatusOr<Skeleton> ReadSkeleton(const std::string& path,
                                      SkeletonFormat format = SkeletonFormat::kAuto);

// Per-point labels (`--labels FILE`): one node index per line, in point
// order, -1 for a point that no node absorbed (Skeleton::kNoNode). Node
// indices are 0-based, in the order of the JSON "id"s and of the PLY and OBJ
// vertices; in SWC, node index i is the id at position i of the file's
// `# node-index` comment (SWC ids are BFS ranks, 1-based).
absl::Status WritePointLabels(const std::string& path, const Skeleton& skeleton);

}  // namespace ogskel::io
