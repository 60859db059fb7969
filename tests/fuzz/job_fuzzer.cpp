// job_fuzzer: the server's upload validation (Job::Add / Job::EndUpload) on
// a stream of SkeletonizeRequest messages, then the job's run. The input is
// a sequence of length-delimited messages (a varint byte count, then the
// message; what gRPC would hand the reactor one by one); the stream ends at
// the first message that does not decode, as a gRPC read would fail there.
// Limits are small so the max-points and memory-budget refusals are reached.
// An accepted upload runs the real core when it is small (so adversarial
// clouds reach the core through the server's path) and a stand-in that
// checks the buffered cloud otherwise.
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "fuzz_check.h"
#include "google/protobuf/io/coded_stream.h"
#include "job.h"
#include "ogskel/v1/convert.h"

namespace {

using ogskel::PointCloudView;
using ogskel::RunControl;
using ogskel::Skeleton;
using ogskel::SkeletonizeOptions;

constexpr std::uint64_t kMaxPoints = 3000;
// Less than kMaxPoints points need, so both limits can be hit.
constexpr std::uint64_t kBudgetBytes = 2000 * ogskel::v1::kBytesPerPoint;
// Clouds up to this size run through the real core.
constexpr std::size_t kCorePoints = 400;

absl::StatusOr<Skeleton> RunCloud(PointCloudView cloud, const SkeletonizeOptions& options,
                                  RunControl* control) {
  for (std::size_t i = 0; i < 3 * cloud.size; ++i) OGSKEL_FUZZ_CHECK(std::isfinite(cloud.xyz[i]));
  if (cloud.size <= kCorePoints) return ogskel::skeletonize(cloud, options, control);
  return Skeleton{};
}

void CheckResult(const Skeleton& sk, std::uint64_t points, bool labels) {
  for (const ogskel::SkeletonNode& n : sk.nodes) {
    for (double c : n.position) OGSKEL_FUZZ_CHECK(std::isfinite(c));
    OGSKEL_FUZZ_CHECK(std::isfinite(n.weight) && std::isfinite(n.radius));
  }
  for (const auto& e : sk.edges) OGSKEL_FUZZ_CHECK(e[0] < e[1] && e[1] < sk.nodes.size());
  if (labels && points <= kCorePoints) {
    OGSKEL_FUZZ_CHECK(sk.point_labels.size() == points);
    for (std::uint32_t l : sk.point_labels) {
      OGSKEL_FUZZ_CHECK(l == Skeleton::kNoNode || l < sk.nodes.size());
    }
  }
  // What the server sends must read back in the client.
  ogskel::v1::SkeletonizeResponse response;
  ogskel::v1::ToProto(sk, &response);
  absl::StatusOr<Skeleton> back = ogskel::v1::FromProto(response);
  OGSKEL_FUZZ_CHECK(back.ok());
  OGSKEL_FUZZ_CHECK(back->nodes.size() == sk.nodes.size() && back->edges == sk.edges &&
                    back->point_labels == sk.point_labels);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using ogskel::server::Job;
  ogskel::server::MemoryBudget budget(kBudgetBytes);
  {
    Job job("fuzz", ogskel::server::JobLimits{kMaxPoints, &budget}, RunCloud);
    google::protobuf::io::CodedInputStream in(data, static_cast<int>(size));
    absl::Status status;
    bool labels = false;
    while (status.ok() && in.CurrentPosition() < static_cast<int>(size)) {
      std::uint32_t length = 0;
      if (!in.ReadVarint32(&length)) break;
      const auto limit = in.PushLimit(static_cast<int>(length));
      ogskel::v1::SkeletonizeRequest request;
      if (!request.ParseFromCodedStream(&in) || !in.ConsumedEntireMessage()) break;
      in.PopLimit(limit);
      if (request.has_options()) labels = request.options().return_labels();
      status = job.Add(request);
      OGSKEL_FUZZ_CHECK(budget.used() <= budget.limit());
      OGSKEL_FUZZ_CHECK(job.points() <= kMaxPoints);
    }
    if (status.ok()) status = job.EndUpload();
    if (!status.ok()) {
      OGSKEL_FUZZ_CHECK(status.code() == absl::StatusCode::kInvalidArgument ||
                        status.code() == absl::StatusCode::kResourceExhausted);
      OGSKEL_FUZZ_CHECK(!status.message().empty());
      job.ReleasePoints();
      OGSKEL_FUZZ_CHECK(budget.used() == 0);
      return 0;
    }
    OGSKEL_FUZZ_CHECK(job.has_options() && job.points() > 0);

    int calls = 0;
    std::optional<absl::StatusOr<Skeleton>> result;
    job.Prepare(
        [&](absl::StatusOr<Skeleton> r) {
          ++calls;
          result = std::move(r);
        },
        nullptr, std::chrono::system_clock::time_point::max());
    job.Run();
    OGSKEL_FUZZ_CHECK(calls == 1);
    // A run gives its points and their budget back as it ends.
    OGSKEL_FUZZ_CHECK(budget.used() == 0);
    if (result->ok()) CheckResult(**result, job.points(), labels);
  }
  OGSKEL_FUZZ_CHECK(budget.used() == 0);
  return 0;
}
