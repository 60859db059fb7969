// skeleton_fuzzer: ParseSkeleton on arbitrary bytes, one binary per format
// (OGSKEL_FUZZ_SKELETON_FORMAT = kJson, kPly, kObj or kSwc). A skeleton that
// parses must be well formed (edges a < b, sorted, once each, inside the
// nodes) and survive a JSON round trip: same nodes and edges, with
// non-finite values coming back as NaN (JSON writes them as null).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_check.h"
#include "ogskel/formats/skeleton_io.h"

#ifndef OGSKEL_FUZZ_SKELETON_FORMAT
#error "define OGSKEL_FUZZ_SKELETON_FORMAT (kJson, kPly, kObj or kSwc)"
#endif

namespace {

// Same double, or a non-finite one that JSON turned into NaN.
bool SameAfterJson(double original, double back) {
  if (std::isfinite(original)) return original == back;
  return std::isnan(back);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using ogskel::io::SkeletonFormat;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<ogskel::Skeleton> sk =
      ogskel::io::ParseSkeleton(bytes, SkeletonFormat::OGSKEL_FUZZ_SKELETON_FORMAT, "fuzz");
  if (!sk.ok()) {
    OGSKEL_FUZZ_CHECK(sk.status().message().substr(0, 6) == "fuzz: ");
    return 0;
  }
  for (std::size_t i = 0; i < sk->edges.size(); ++i) {
    const auto& e = sk->edges[i];
    OGSKEL_FUZZ_CHECK(e[0] < e[1] && e[1] < sk->nodes.size());
    OGSKEL_FUZZ_CHECK(i == 0 || sk->edges[i - 1] < e);
  }

  absl::StatusOr<std::string> json = ogskel::io::SerializeSkeleton(*sk, SkeletonFormat::kJson);
  OGSKEL_FUZZ_CHECK(json.ok());
  absl::StatusOr<ogskel::Skeleton> back =
      ogskel::io::ParseSkeleton(*json, SkeletonFormat::kJson, "round trip");
  OGSKEL_FUZZ_CHECK(back.ok());
  OGSKEL_FUZZ_CHECK(back->nodes.size() == sk->nodes.size());
  OGSKEL_FUZZ_CHECK(back->edges == sk->edges);
  for (std::size_t i = 0; i < sk->nodes.size(); ++i) {
    const ogskel::SkeletonNode& a = sk->nodes[i];
    const ogskel::SkeletonNode& b = back->nodes[i];
    for (int k = 0; k < 3; ++k) OGSKEL_FUZZ_CHECK(SameAfterJson(a.position[k], b.position[k]));
    OGSKEL_FUZZ_CHECK(SameAfterJson(a.weight, b.weight));
    OGSKEL_FUZZ_CHECK(SameAfterJson(a.radius, b.radius));
  }
  return 0;
}
