#include "common.h"
#include "formats_internal.h"
namespace ogskel::io::internal {
bool LooksLikePcd(std::string_view) { return false; }
absl::StatusOr<PointCloud> ParsePcd(std::string_view, std::string_view name, CloudFileInfo*) { return Unsupported(name, "todo"); }
absl::StatusOr<std::string> SerializePcd(PointCloudView, CloudEncoding) { return absl::UnimplementedError("todo"); }
}
