#include "job.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_format.h"
#include "ogskel/v1/convert.h"

namespace ogskel::server {
namespace {

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

constexpr std::size_t kMaxClientJobId = 128;

}  // namespace

Job::Job(std::string id, JobLimits limits, SkeletonizeFn fn)
    : id_(std::move(id)),
      limits_(limits),
      fn_(std::move(fn)),
      reservation_(limits.budget),
      created_(std::chrono::steady_clock::now()) {}

absl::Status Job::Add(const v1::SkeletonizeRequest& request) {
  ++messages_;
  switch (request.payload_case()) {
    case v1::SkeletonizeRequest::kOptions: {
      if (has_options_) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "options sent twice (message %d): only the first message of the stream may carry "
            "JobOptions, every later one points",
            messages_));
      }
      const v1::JobOptions& o = request.options();
      absl::StatusOr<SkeletonizeOptions> options = v1::ToCoreOptions(o);
      if (!options.ok()) return options.status();
      options_ = *options;
      origin_ = *v1::OriginOf(o);  // checked by ToCoreOptions
      client_job_id_ = o.client_job_id().substr(0, kMaxClientJobId);
      expected_ = o.expected_points();
      if (expected_ > limits_.max_points) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "JobOptions.expected_points=%d exceeds the server's limit --max-points=%d",
            expected_, limits_.max_points));
      }
      if (expected_ > 0) {
        if (absl::Status s = CheckFitsBudget(expected_, "JobOptions.expected_points="); !s.ok()) {
          return s;
        }
        if (!reservation_.Grow(expected_ * v1::kBytesPerPoint)) {
          return absl::ResourceExhaustedError(absl::StrFormat(
              "memory budget exhausted: %d points need %d bytes but only %d of "
              "--memory-budget-bytes=%d are free; retry later",
              expected_, expected_ * v1::kBytesPerPoint,
              limits_.budget->limit() - std::min(limits_.budget->limit(), limits_.budget->used()),
              limits_.budget->limit()));
        }
        xyz_.reserve(3 * expected_);
      }
      has_options_ = true;
      return absl::OkStatus();
    }
    case v1::SkeletonizeRequest::kPoints: {
      if (!has_options_) {
        return absl::InvalidArgumentError(
            "the first message must carry options (JobOptions), not points");
      }
      const std::string& bytes = request.points();
      if (bytes.size() % v1::kBytesPerPoint != 0) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "points chunk of %d bytes (message %d) is not a multiple of 12 bytes (3 "
            "little-endian float32 per point)",
            bytes.size(), messages_));
      }
      const std::uint64_t total = points_ + bytes.size() / v1::kBytesPerPoint;
      if (expected_ > 0 && total > expected_) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "more points than announced: JobOptions.expected_points=%d, the stream has at "
            "least %d",
            expected_, total));
      }
      if (total > limits_.max_points) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "the cloud exceeds the server's limit --max-points=%d (at least %d points sent)",
            limits_.max_points, total));
      }
      if (absl::Status s = CheckFitsBudget(total, "a cloud of at least "); !s.ok()) return s;
      if (!reservation_.Grow(total * v1::kBytesPerPoint)) {
        return absl::ResourceExhaustedError(absl::StrFormat(
            "memory budget exhausted: buffering %d points needs %d bytes, more than is free of "
            "--memory-budget-bytes=%d (%d in use by all jobs); retry later",
            total, total * v1::kBytesPerPoint, limits_.budget->limit(),
            limits_.budget->used()));
      }
      if (absl::Status s = v1::DecodePoints(bytes, points_, &xyz_); !s.ok()) return s;
      points_ = total;
      return absl::OkStatus();
    }
    case v1::SkeletonizeRequest::PAYLOAD_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "message %d carries neither options nor points", messages_));
}

absl::Status Job::CheckFitsBudget(std::uint64_t points, const char* what) const {
  const std::uint64_t bytes = points * v1::kBytesPerPoint;
  if (bytes <= limits_.budget->limit()) return absl::OkStatus();
  // Retrying cannot help: even an idle server never has this much.
  return absl::InvalidArgumentError(absl::StrFormat(
      "%s%d points need %d bytes, more than the whole --memory-budget-bytes=%d: this server "
      "can never buffer it (at most %d points); send it to a server with a larger budget",
      what, points, bytes, limits_.budget->limit(), limits_.budget->limit() / v1::kBytesPerPoint));
}

absl::Status Job::EndUpload() {
  seconds_upload_ = Seconds(std::chrono::steady_clock::now() - created_);
  if (!has_options_) {
    return absl::InvalidArgumentError(
        "the stream ended without options: the first message must carry JobOptions");
  }
  if (points_ == 0) return absl::InvalidArgumentError("empty cloud: the stream carried no points");
  if (expected_ > 0 && points_ < expected_) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the stream ended after %d of the %d points announced in JobOptions.expected_points",
        points_, expected_));
  }
  return absl::OkStatus();
}

void Job::Prepare(DoneFn done, ProgressFn progress,
                  std::chrono::system_clock::time_point deadline) {
  done_ = std::move(done);
  deadline_ = deadline;
  // The deadline is also checked from the progress callback, so a running
  // job stops at its deadline even if gRPC's own cancellation comes late.
  control_.set_progress([this, progress = std::move(progress)](Phase phase, double fraction) {
    if (!control_.cancelled() && DeadlinePassed()) control_.Cancel();
    if (progress) progress(phase, fraction);
  });
  submitted_ = std::chrono::steady_clock::now();
}

bool CancelledByDeadline(std::chrono::system_clock::time_point deadline) {
  return deadline != std::chrono::system_clock::time_point::max() &&
         std::chrono::system_clock::now() + kDeadlineSlack >= deadline;
}

bool Job::DeadlinePassed() const {
  return deadline_ != std::chrono::system_clock::time_point::max() &&
         std::chrono::system_clock::now() >= deadline_;
}

void Job::Release() {
  xyz_.clear();
  xyz_.shrink_to_fit();
  reservation_.Reset();
}

void Job::Run() {
  const auto start = std::chrono::steady_clock::now();
  seconds_queued_ = Seconds(start - submitted_);
  absl::StatusOr<Skeleton> result;
  if (DeadlinePassed()) {
    result = absl::DeadlineExceededError(absl::StrFormat(
        "the deadline passed while the job waited %.3f s for a worker", seconds_queued_));
  } else if (control_.cancelled()) {
    result = CancelledByDeadline(deadline_)
                 ? absl::DeadlineExceededError("the deadline passed before the job started")
                 : absl::CancelledError("the job was cancelled before it started");
  } else {
    const PointCloudView cloud{xyz_.data(), static_cast<std::size_t>(points_)};
    result = fn_ ? fn_(cloud, options_, &control_) : skeletonize(cloud, options_, &control_);
    if (!result.ok() && control_.cancelled()) {
      result = CancelledByDeadline(deadline_)
                   ? absl::DeadlineExceededError("the deadline passed while the job was running")
                   : absl::CancelledError("the job was cancelled while running");
    }
  }
  seconds_run_ = Seconds(std::chrono::steady_clock::now() - start);
  Release();
  DoneFn done = std::move(done_);
  done(std::move(result));
}

void Job::Drop(const absl::Status& why) {
  seconds_queued_ = Seconds(std::chrono::steady_clock::now() - submitted_);
  Release();
  DoneFn done = std::move(done_);
  done(why);
}

}  // namespace ogskel::server
