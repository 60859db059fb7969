// ogskel info CLOUD: what a point-cloud file holds.
#include <cmath>
#include <cstdio>
#include <limits>

#include "commands.h"
#include "common.h"
#include "ogskel/formats/point_cloud_io.h"

namespace ogskel::cli {

const char kInfoHelp[] =
    "Usage: ogskel info CLOUD [--input-format auto|ply|xyz|pcd|las]\n"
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
  std::printf("min:       %.6g %.6g %.6g\n", lo[0], lo[1], lo[2]);
  std::printf("max:       %.6g %.6g %.6g\n", hi[0], hi[1], hi[2]);
  std::printf("extent:    %.6g %.6g %.6g\n", hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  std::printf("centroid:  %.6g %.6g %.6g\n", sum[0] / finite, sum[1] / finite, sum[2] / finite);
  return kExitOk;
}

}  // namespace ogskel::cli
