#include "common.h"
#include "formats_internal.h"
namespace ogskel::io::internal {
absl::StatusOr<PointCloud> ParseLas(std::string_view, std::string_view name, CloudFileInfo*) { return Unsupported(name, "todo"); }
absl::StatusOr<std::string> SerializeLas(PointCloudView, CloudEncoding) { return absl::UnimplementedError("todo"); }
}
