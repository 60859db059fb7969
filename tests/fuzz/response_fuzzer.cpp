// response_fuzzer: the client's side of the wire. A SkeletonizeResponse from
// a server (or anything claiming to be one) is decoded and converted with
// v1::FromProto; what converts must satisfy FromProto's promises and convert
// back to the same message content.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_check.h"
#include "ogskel/v1/convert.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ogskel::v1::SkeletonizeResponse response;
  if (!response.ParseFromArray(data, static_cast<int>(size))) return 0;
  absl::StatusOr<ogskel::Skeleton> sk = ogskel::v1::FromProto(response);
  if (!sk.ok()) {
    OGSKEL_FUZZ_CHECK(sk.status().code() == absl::StatusCode::kInvalidArgument);
    return 0;
  }
  const std::size_t n = sk->nodes.size();
  OGSKEL_FUZZ_CHECK(static_cast<std::size_t>(response.positions_size()) / 3 == n);
  for (const auto& e : sk->edges) OGSKEL_FUZZ_CHECK(e[0] < e[1] && e[1] < n);
  for (std::uint32_t l : sk->point_labels) {
    OGSKEL_FUZZ_CHECK(l == ogskel::Skeleton::kNoNode || l < n);
  }

  ogskel::v1::SkeletonizeResponse again;
  ogskel::v1::ToProto(*sk, &again);
  absl::StatusOr<ogskel::Skeleton> back = ogskel::v1::FromProto(again);
  OGSKEL_FUZZ_CHECK(back.ok());
  OGSKEL_FUZZ_CHECK(back->edges == sk->edges && back->point_labels == sk->point_labels);
  OGSKEL_FUZZ_CHECK(back->nodes.size() == n);
  for (std::size_t i = 0; i < n; ++i) {
    // Bit for bit: doubles go through the wire unchanged, NaN included.
    const ogskel::SkeletonNode& a = sk->nodes[i];
    const ogskel::SkeletonNode& b = back->nodes[i];
    OGSKEL_FUZZ_CHECK(std::memcmp(&a, &b, sizeof a) == 0);
  }
  return 0;
}
