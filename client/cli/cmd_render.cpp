// ogskel render CLOUD [SKELETON] -o picture.png: a headless picture.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "absl/strings/str_cat.h"
#include "commands.h"
#include "common.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "render.h"

namespace ogskel::cli {

const char kRenderHelp[] =
    "Usage: ogskel render CLOUD [SKELETON] -o PICTURE.png [options]\n"
    "\n"
    "Draws orthographic views of CLOUD side by side (front X-Y, side Z-Y, top X-Z):\n"
    "points in grey, shaded by density, and, when SKELETON is given (any format\n"
    "`skeletonize` writes), its edges in red with endpoints in blue and junctions\n"
    "in green.\n"
    "\n"
    "Options:\n"
    "  -o, --output FILE   the PNG to write (required)\n"
    "  --size PX           picture width in pixels (default 1800)\n"
    "  --views LIST        comma-separated front,side,top, or all (default all)\n"
    "  --input-format F    auto, ply, xyz, pcd, las, obj, stl or off (default auto)\n"
    "  -h, --help          show this help\n";

int RunRender(const std::vector<std::string>& argv) {
  constexpr const char* kCmd = "render";
  Args args;
  int code = 0;
  if (!ParseCommandLine(kCmd,
                        {{"output", 'o', true},
                         {"size", 0, true},
                         {"views", 0, true},
                         {"input-format", 0, true}},
                        argv, &args, &code))
    return code;
  if (args.Has("help")) {
    std::fputs(kRenderHelp, stdout);
    return kExitOk;
  }
  const auto& pos = args.positionals();
  if (pos.empty()) return UsageError(kCmd, "missing CLOUD file");
  if (pos.size() > 2) return UsageError(kCmd, absl::StrCat("unexpected argument '", pos[2], "'"));
  const auto output = args.Value("output");
  if (!output) return UsageError(kCmd, "missing -o PICTURE.png");
  if (Extension(*output) != "png")
    return UsageError(kCmd, absl::StrCat("-o ", *output, ": the picture must be a .png file"));
  RenderOptions options;
  auto size = args.GetUint("size", 1800, 64, 16384);
  if (!size.ok()) return UsageError(kCmd, size.status());
  options.width = static_cast<int>(*size);
  if (auto views = args.Value("views")) {
    auto parsed = ParseViews(*views);
    if (!parsed.ok()) return UsageError(kCmd, parsed.status());
    options.views = *parsed;
  }
  io::CloudFormat input_format = io::CloudFormat::kAuto;
  if (auto name = args.Value("input-format")) {
    auto parsed = io::ParseCloudFormat(*name);
    if (!parsed.ok()) return UsageError(kCmd, parsed.status());
    input_format = *parsed;
  }

  absl::StatusOr<io::PointCloud> cloud = io::ReadPointCloud(pos[0], input_format);
  if (!cloud.ok()) return Failure(FileError(pos[0], cloud.status()));
  std::optional<Skeleton> skeleton;
  options.title = std::filesystem::path(pos[0]).filename().string();
  if (pos.size() == 2) {
    absl::StatusOr<Skeleton> read = io::ReadSkeleton(pos[1]);
    if (!read.ok()) return Failure(FileError(pos[1], read.status()));
    skeleton = *std::move(read);
    options.title += " + " + std::filesystem::path(pos[1]).filename().string();
    // The skeleton is in the file's own coordinates, the points relative to
    // their origin (georeferenced clouds): draw both in the points' frame.
    for (SkeletonNode& node : skeleton->nodes) {
      for (int a = 0; a < 3; ++a) node.position[a] -= cloud->origin[a];
    }
  }
  const Image image = Render(cloud->view(), skeleton ? &*skeleton : nullptr, options);
  if (absl::Status s = WritePng(*output, image); !s.ok()) return Failure(FileError(*output, s));
  return kExitOk;
}

}  // namespace ogskel::cli
