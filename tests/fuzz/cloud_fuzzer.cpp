// cloud_fuzzer: ParsePointCloud on arbitrary bytes, one binary per format
// (OGSKEL_FUZZ_CLOUD_FORMAT = kPly, kXyz, kPcd, kLas or kAuto). Beyond "no
// crash, leak or undefined behaviour", a cloud that parses must survive a
// binary PLY round trip bit for bit (NaN payloads included), so a reader that
// hands back a buffer it did not fully fill shows up too.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "fuzz_check.h"
#include "ogskel/formats/point_cloud_io.h"

#ifndef OGSKEL_FUZZ_CLOUD_FORMAT
#error "define OGSKEL_FUZZ_CLOUD_FORMAT (kPly, kXyz, kPcd, kLas or kAuto)"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using ogskel::io::CloudFormat;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  ogskel::io::CloudFileInfo info;
  absl::StatusOr<ogskel::io::PointCloud> cloud =
      ogskel::io::ParsePointCloud(bytes, CloudFormat::OGSKEL_FUZZ_CLOUD_FORMAT, "fuzz", &info);
  if (!cloud.ok()) {
    // Errors name the input, so a user can tell which file was bad.
    OGSKEL_FUZZ_CHECK(cloud.status().message().substr(0, 6) == "fuzz: ");
    return 0;
  }
  OGSKEL_FUZZ_CHECK(cloud->xyz.size() % 3 == 0);
  OGSKEL_FUZZ_CHECK(info.format != CloudFormat::kAuto);

  absl::StatusOr<std::string> ply =
      ogskel::io::SerializePointCloud(cloud->view(), CloudFormat::kPly);
  OGSKEL_FUZZ_CHECK(ply.ok());
  absl::StatusOr<ogskel::io::PointCloud> back =
      ogskel::io::ParsePointCloud(*ply, CloudFormat::kPly, "round trip");
  OGSKEL_FUZZ_CHECK(back.ok());
  OGSKEL_FUZZ_CHECK(back->xyz.size() == cloud->xyz.size());
  OGSKEL_FUZZ_CHECK(cloud->xyz.empty() ||
                    std::memcmp(back->xyz.data(), cloud->xyz.data(),
                                cloud->xyz.size() * sizeof(float)) == 0);
  return 0;
}
