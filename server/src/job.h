// job.h: one skeletonization job: its upload (validated message by message),
// its budgeted point buffer, and its run on a worker. No gRPC here; the
// reactors in service.cpp drive it.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeletonize.h"
#include "job_limits.h"
#include "ogskel/server/options.h"
#include "ogskel/v1/skeletonizer.pb.h"
#include "worker_pool.h"

namespace ogskel::server {

// kDeadlineSlack: a call cancelled less than this before its deadline is
// taken to have been cancelled by it. gRPC does not say why a call was
// cancelled, and the server's copy of the deadline (set when the call's
// headers arrive) lies a little after the client's, so a client's deadline
// cancels the call just before the server's passes; the client then sees
// DEADLINE_EXCEEDED, and so should the server's logs and metrics.
inline constexpr std::chrono::milliseconds kDeadlineSlack{250};

// CancelledByDeadline tells whether a call with `deadline` (time_point::max()
// for none) that is cancelled now was cancelled by its deadline.
bool CancelledByDeadline(std::chrono::system_clock::time_point deadline);

class Job final : public PoolTask {
 public:
  // DoneFn receives the result, exactly once, on a worker thread (or the
  // thread that dropped the job). ProgressFn is called on the worker thread.
  using DoneFn = std::function<void(absl::StatusOr<Skeleton> result)>;
  using ProgressFn = std::function<void(Phase phase, double fraction)>;

  Job(std::string id, JobLimits limits, SkeletonizeFn fn);

  // Add validates and applies one message of the upload stream:
  // InvalidArgument for a malformed stream or a cloud larger than the whole
  // memory budget (it can never fit), ResourceExhausted when the budget is
  // used up for now. After an error the job must not be used further.
  absl::Status Add(const v1::SkeletonizeRequest& request);
  // EndUpload checks the complete stream (options seen, points present, as
  // many as announced).
  absl::Status EndUpload();

  // Before submitting to the pool: where results go, and the deadline.
  void Prepare(DoneFn done, ProgressFn progress, std::chrono::system_clock::time_point deadline);
  // Cancel asks a running (or about-to-run) job to stop: it then finishes
  // with Cancelled (or DeadlineExceeded when the deadline has passed).
  void Cancel() { control_.Cancel(); }

  // ReleasePoints frees the buffered points and their memory budget at once
  // (for a failed upload; a run releases them itself when it ends). Not
  // concurrently with Add().
  void ReleasePoints() { Release(); }

  void Run() override;
  void Drop(const absl::Status& why) override;

  // Read-only facts for logging; valid while the caller owns the job. The
  // timings are final once DoneFn ran.
  const std::string& id() const { return id_; }
  const std::string& client_job_id() const { return client_job_id_; }
  bool has_options() const { return has_options_; }
  std::uint64_t points() const { return points_; }
  // JobOptions.origin: the response's positions get it added back.
  const std::array<double, 3>& origin() const { return origin_; }
  double seconds_upload() const { return seconds_upload_; }
  double seconds_queued() const { return seconds_queued_; }
  double seconds_run() const { return seconds_run_; }

 private:
  // CheckFitsBudget: InvalidArgument when `points` need more than the whole
  // budget; `what` starts the message.
  absl::Status CheckFitsBudget(std::uint64_t points, const char* what) const;
  void Release();
  bool DeadlinePassed() const;

  const std::string id_;
  const JobLimits limits_;
  const SkeletonizeFn fn_;
  Reservation reservation_;
  RunControl control_;
  DoneFn done_;
  std::chrono::system_clock::time_point deadline_ = std::chrono::system_clock::time_point::max();

  // Upload state (touched by one reaction at a time).
  bool has_options_ = false;
  std::uint64_t messages_ = 0;
  SkeletonizeOptions options_;
  std::string client_job_id_;
  std::array<double, 3> origin_{0, 0, 0};
  std::uint64_t expected_ = 0;
  std::uint64_t points_ = 0;
  std::vector<float> xyz_;

  std::chrono::steady_clock::time_point created_;
  std::chrono::steady_clock::time_point submitted_;
  double seconds_upload_ = 0;
  double seconds_queued_ = 0;
  double seconds_run_ = 0;
};

}  // namespace ogskel::server
