// ogskel/formats/labelled_cloud.h: the input points with the node each one
// went to (`ogskel skeletonize --labels-ply`), for viewing the segmentation in
// CloudCompare, MeshLab or Open3D.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/formats/point_cloud_io.h"

namespace ogskel::io {

// SerializeLabelledCloud: binary little-endian PLY, element vertex with
// `double x y z` in the input's own coordinates (cloud.origin added back)
// and `int node` (the node index, -1 for a point no node absorbed).
// InvalidArgument when there is not one label per point.
absl::StatusOr<std::string> SerializeLabelledCloud(const PointCloud& cloud,
                                                   const std::vector<std::uint32_t>& labels);

// WriteLabelledCloud writes it atomically (WriteFileAtomically).
absl::Status WriteLabelledCloud(const std::string& path, const PointCloud& cloud,
                                const std::vector<std::uint32_t>& labels);

}  // namespace ogskel::io
