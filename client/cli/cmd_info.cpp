// ogskel info CLOUD: what a point-cloud file holds.
#include <cmath>
#include <cstdio>
#include <limits>

#include "commands.h"
#include "common.h"
#include "ogskel/formats/point_cloud_io.h"

namespace ogskel::cli {

const char kInfoHelp[] =
    "Usage: ogskel info CLOUD [--input-format auto|ply|xyz|pcd|las|obj|stl|off]\n"
    "\n"
    "Prints the file's format and variant, the number of points, the bounding box\n"
    "(min, max, extent) and the centroid of the points.\n"
    "\n"
    "Options:\n"
    "  --input-format F  read CLOUD as F instead of guessing from its content (default auto)\n"
    "  -h, --help        show this help\n";

int RunInfo(const std::vector<std::string>& argv) {
  Args args;
  int code = 0;
  if (!ParseCommandLine("info", {{"input-format", 0, true}}, argv, &args, &code)) return code;
  if (args.Has("help")) {
    std::fputs(kInfoHelp, stdout);
    return kExitOk;
  }
  if (args.positionals().empty()) return UsageError("info", "missing CLOUD file");
  if (args.positionals().size() > 1)
    return UsageError("info", "info takes one CLOUD file, got " +
                                  std::to_string(args.positionals().size()));
  io::CloudFormat format = io::CloudFormat::kAuto;
  if (auto name = args.Value("input-format")) {
    auto parsed = io::ParseCloudFormat(*name);
    if (!parsed.ok()) return UsageError("info", parsed.status());
    format = *parsed;
  }
  const std::string& path = args.positionals()[0];
  io::CloudFileInfo info;
  absl::StatusOr<io::PointCloud> cloud = io::ReadPointCloud(path, format, &info);
  if (!cloud.ok()) return Failure(FileError(path, cloud.status()));

  const std::size_t n = cloud->size();
  double lo[3], hi[3], sum[3] = {0, 0, 0};
  std::size_t finite = 0;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::infinity();
    hi[a] = -lo[a];
  }
  // Relative to the origin, as read; shown in the file's own coordinates.
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = cloud->xyz.data() + 3 * i;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    ++finite;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(p[a]));
      hi[a] = std::max(hi[a], double(p[a]));
      sum[a] += p[a];
    }
  }
  const io::Origin& o = cloud->origin;
  std::printf("file:      %s\n", path.c_str());
  const std::string_view fmt = io::CloudFormatName(info.format);
  std::printf("format:    %.*s%s%s\n", static_cast<int>(fmt.size()), fmt.data(),
              info.variant.empty() ? "" : ", ", info.variant.c_str());
  std::printf("points:    %zu\n", n);
  if (finite < n) std::printf("non-finite: %zu points with a NaN or infinite coordinate\n", n - finite);
  if (finite == 0) {
    std::printf("bounds:    none\n");
    return kExitOk;
  }
  if (o != io::Origin{0, 0, 0}) {
    std::printf("origin:    %.10g %.10g %.10g (points are read relative to it)\n", o[0], o[1], o[2]);
  }
  std::printf("min:       %.10g %.10g %.10g\n", io::FromLocal(lo[0], o[0]), io::FromLocal(lo[1], o[1]),
              io::FromLocal(lo[2], o[2]));
  std::printf("max:       %.10g %.10g %.10g\n", io::FromLocal(hi[0], o[0]), io::FromLocal(hi[1], o[1]),
              io::FromLocal(hi[2], o[2]));
  std::printf("extent:    %.6g %.6g %.6g\n", hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  std::printf("centroid:  %.10g %.10g %.10g\n", io::FromLocal(sum[0] / finite, o[0]),
              io::FromLocal(sum[1] / finite, o[1]), io::FromLocal(sum[2] / finite, o[2]));
  return kExitOk;
}

}  // namespace ogskel::cli
