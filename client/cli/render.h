// render.h: a small software rasteriser for `ogskel render`: orthographic
// views of a point cloud (density-shaded grey splats) with its skeleton on
// top (thick red edges, dots for nodes; endpoints blue, junctions green).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/skeleton.h"
#include "png_writer.h"

namespace ogskel::cli {

enum class View {
  kFront,  // X right, Y up
  kSide,   // Z right, Y up
  kTop,    // X right, Z down (seen from +Y)
};

// ParseViews reads "front,side,top" (any non-empty subset, in any order, no
// repeats) or "all"; InvalidArgument naming the bad word otherwise.
absl::StatusOr<std::vector<View>> ParseViews(std::string_view text);
std::string_view ViewName(View view);

struct RenderOptions {
  int width = 1800;  // total picture width; each view gets a square panel of width / views
  std::vector<View> views = {View::kFront, View::kSide, View::kTop};
  std::string title;  // shown in the footer, e.g. the file names
};

// Render draws the views side by side, all at one common scale fitted to the
// bounding box of the points and skeleton nodes (non-finite points are
// skipped). `skeleton` may be null (points only). Width must be >= 64.
Image Render(PointCloudView cloud, const Skeleton* skeleton, const RenderOptions& options);

}  // namespace ogskel::cli
