#include "call.h"

#include <algorithm>
#include <charconv>
#include <memory>
#include <mutex>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "client_impl.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/status_mapping.h"

namespace ogskel::client_internal {
namespace {

// Retryable: only a busy or unreachable server is worth another attempt;
// UNAUTHENTICATED in particular is not (the same token would be sent again).
bool Retryable(absl::StatusCode code) {
  return code == absl::StatusCode::kUnavailable || code == absl::StatusCode::kResourceExhausted;
}

class Attempt;

// Call is one Skeletonize call across its attempts. Shared by the current
// attempt, a pending backoff and (weakly) the cancel token.
class Call : public std::enable_shared_from_this<Call> {
 public:
  Call(Client::Impl* impl, PointCloudView cloud, v1::JobOptions options, CallOptions call,
       SkeletonCallback done)
      : impl_(impl),
        cloud_(cloud),
        options_(std::move(options)),
        call_(std::move(call)),
        done_(std::move(done)),
        deadline_(DeadlineOf(call_)) {
    if (call_.chunk_points == 0) call_.chunk_points = 1;
    options_.set_expected_points(cloud.size);
    options_.set_client_job_id(call_.client_job_id);
    v1::SetOrigin(call_.origin, &options_);
  }

  void Start();
  void Cancel();
  // DropAttempt releases the call's reference to the attempt that ended.
  void DropAttempt();
  // AttemptDone is called by an attempt's OnDone.
  void AttemptDone(const grpc::Status& status, long long pushback,
                   absl::StatusOr<Skeleton> result);

  Client::Impl* impl() const { return impl_; }
  PointCloudView cloud() const { return cloud_; }
  const v1::JobOptions& options() const { return options_; }
  const CallOptions& call() const { return call_; }
  Clock::time_point deadline() const { return deadline_; }

 private:
  void StartAttempt();
  void Finish(absl::StatusOr<Skeleton> result);

  Client::Impl* const impl_;
  const PointCloudView cloud_;
  v1::JobOptions options_;
  CallOptions call_;
  SkeletonCallback done_;
  const Clock::time_point deadline_;
  std::uint64_t cancel_id_ = 0;

  std::mutex mu_;
  int attempts_ ABSL_GUARDED_BY(mu_) = 0;
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
  std::shared_ptr<Attempt> current_ ABSL_GUARDED_BY(mu_);
  std::uint64_t backoff_task_ ABSL_GUARDED_BY(mu_) = 0;  // pending scheduler task, 0 = none
};

// Attempt is one SkeletonizeStream RPC: writes the options and the chunks
// one at a time (encoding each just before it is sent), reads events until
// the stream ends. Keeps itself alive until OnDone.
class Attempt : public grpc::ClientBidiReactor<v1::SkeletonizeRequest, v1::SkeletonizeEvent> {
 public:
  explicit Attempt(std::shared_ptr<Call> call) : active_(call->impl()), call_(std::move(call)) {}

  void Start(std::shared_ptr<Attempt> self) {
    self_ = std::move(self);
    call_->impl()->Prepare(call_->deadline(), &ctx_);
    call_->impl()->stub_->async()->SkeletonizeStream(&ctx_, this);
    *request_.mutable_options() = call_->options();
    StartWrite(&request_);
    StartRead(&event_);
    StartCall();
  }

  void TryCancel() { ctx_.TryCancel(); }

  void OnWriteDone(bool ok) override {
    if (!ok) return;  // the stream is broken; OnDone follows
    const PointCloudView cloud = call_->cloud();
    if (next_ < cloud.size) {
      const std::size_t n = std::min(call_->call().chunk_points, cloud.size - next_);
      request_.Clear();
      v1::EncodePoints(cloud.point(next_), n, request_.mutable_points());
      next_ += n;
      StartWrite(&request_);
    } else {
      StartWritesDone();
    }
  }

  void OnReadDone(bool ok) override {
    if (!ok) return;
    const CallOptions& call = call_->call();
    switch (event_.event_case()) {
      case v1::SkeletonizeEvent::kAccepted:
        if (call.on_accepted)
          call.on_accepted(event_.accepted().queue_position(), event_.accepted().job_id());
        break;
      case v1::SkeletonizeEvent::kProgress:
        if (call.on_progress)
          call.on_progress(v1::FromProto(event_.progress().phase()), event_.progress().fraction());
        break;
      case v1::SkeletonizeEvent::kResult:
        result_ = v1::FromProto(event_.result());
        has_result_ = true;
        break;
      default:
        break;
    }
    StartRead(&event_);
  }

  void OnDone(const grpc::Status& status) override {
    long long pushback = -1;
    const auto& trailers = ctx_.GetServerTrailingMetadata();
    if (auto it = trailers.find("grpc-retry-pushback-ms"); it != trailers.end()) {
      long long v = -1;
      const char* begin = it->second.data();
      const char* end = begin + it->second.size();
      if (auto [p, ec] = std::from_chars(begin, end, v); ec == std::errc() && p == end && v >= 0)
        pushback = v;
    }
    absl::StatusOr<Skeleton> result = absl::InternalError("the server sent no result");
    if (has_result_) result = std::move(result_);
    const grpc::Status final_status = status;
    std::shared_ptr<Call> call = std::move(call_);
    // Destroy this attempt (its ClientContext and channel reference) before
    // the call can finish: once it has, the client may be destroyed, and the
    // channel's last reference dropped on this gRPC thread would tear down
    // gRPC's callback threads from one of them (gRPC 1.51 then frees its
    // completion queue twice).
    call->DropAttempt();
    self_.reset();  // the last reference: `this` is gone from here on
    call->AttemptDone(final_status, pushback, std::move(result));
  }

 private:
  // ActiveRef counts the attempt as active in the client until it is
  // destroyed; first member, so it is released after ctx_.
  struct ActiveRef {
    explicit ActiveRef(Client::Impl* client) : impl(client) { impl->CallStarted(); }
    ~ActiveRef() { impl->CallEnded(); }
    ActiveRef(const ActiveRef&) = delete;
    ActiveRef& operator=(const ActiveRef&) = delete;
    Client::Impl* const impl;
  };

  ActiveRef active_;
  std::shared_ptr<Call> call_;
  std::shared_ptr<Attempt> self_;
  grpc::ClientContext ctx_;
  v1::SkeletonizeRequest request_;
  v1::SkeletonizeEvent event_;
  std::size_t next_ = 0;  // next point to send
  bool has_result_ = false;
  absl::StatusOr<Skeleton> result_;
};

void Call::Start() {
  impl_->CallStarted();
  if (call_.cancel != nullptr) {
    std::weak_ptr<Call> weak = weak_from_this();
    cancel_id_ = call_.cancel->Register([weak] {
      if (auto self = weak.lock()) self->Cancel();
    });
  }
  StartAttempt();
}

void Call::StartAttempt() {
  std::shared_ptr<Attempt> attempt;
  {
    std::lock_guard<std::mutex> lock(mu_);
    backoff_task_ = 0;
    if (cancelled_) {
      // Fall through to Finish below.
    } else {
      ++attempts_;
      attempt = std::make_shared<Attempt>(shared_from_this());
      current_ = attempt;
    }
  }
  if (!attempt) {
    Finish(absl::CancelledError("the call was cancelled"));
    return;
  }
  attempt->Start(attempt);
}

void Call::Cancel() {
  std::shared_ptr<Attempt> attempt;
  std::uint64_t task = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
    attempt = current_;
    task = backoff_task_;
  }
  // Outside the lock: either may finish the call on this thread.
  if (attempt) attempt->TryCancel();
  if (task != 0) impl_->scheduler_.RunNow(task);
}

void Call::DropAttempt() {
  std::shared_ptr<Attempt> attempt;
  {
    std::lock_guard<std::mutex> lock(mu_);
    attempt = std::move(current_);
  }
  // Outside the lock: this may destroy the attempt.
}

void Call::AttemptDone(const grpc::Status& status, long long pushback,
                       absl::StatusOr<Skeleton> result) {
  absl::Status error = v1::FromGrpcStatus(status);
  if (status.ok() && !result.ok()) error = result.status();
  int attempts;
  bool cancelled;
  {
    std::lock_guard<std::mutex> lock(mu_);
    attempts = attempts_;
    cancelled = cancelled_;
  }
  if (error.ok()) {
    Finish(std::move(result));
    return;
  }
  if (cancelled && error.code() != absl::StatusCode::kDeadlineExceeded) {
    Finish(absl::CancelledError("the call was cancelled"));
    return;
  }
  const RetryPolicy& policy = call_.retry;
  if (!Retryable(error.code()) || (policy.max_attempts > 0 && attempts >= policy.max_attempts)) {
    Finish(error);
    return;
  }
  const std::chrono::milliseconds delay = impl_->Backoff(policy, attempts, pushback);
  const Clock::time_point when = Clock::now() + delay;
  if (when >= deadline_) {
    Finish(error);  // no time left for another attempt: the last error says most
    return;
  }
  if (call_.on_retry) call_.on_retry(error, attempts, delay);
  std::shared_ptr<Call> self = shared_from_this();
  std::lock_guard<std::mutex> lock(mu_);
  if (cancelled_) {
    // Cancelled after the check above: start (and at once finish) now.
    backoff_task_ = impl_->scheduler_.At(Clock::time_point::min(), [self] { self->StartAttempt(); });
  } else {
    backoff_task_ = impl_->scheduler_.At(when, [self] { self->StartAttempt(); });
  }
}

void Call::Finish(absl::StatusOr<Skeleton> result) {
  if (call_.cancel != nullptr) call_.cancel->Unregister(cancel_id_);
  SkeletonCallback done = std::move(done_);
  Client::Impl* impl = impl_;
  done(std::move(result));
  impl->CallEnded();  // last: the client may be destroyed from here on
}

}  // namespace

}  // namespace ogskel::client_internal

namespace ogskel {

absl::Status ValidateRetryPolicy(const RetryPolicy& p) {
  if (p.max_attempts < 0) {
    return absl::InvalidArgumentError("retry.max_attempts must be >= 0 (0 = until the deadline)");
  }
  if (p.initial_backoff.count() < 0 || p.max_backoff.count() < 0 || p.max_pushback.count() < 0) {
    return absl::InvalidArgumentError("retry backoffs must be >= 0");
  }
  if (!(p.jitter >= 0 && p.jitter <= 1)) return absl::InvalidArgumentError("retry.jitter must be 0 .. 1");
  if (!(p.backoff_multiplier >= 1)) {
    return absl::InvalidArgumentError("retry.backoff_multiplier must be >= 1");
  }
  return absl::OkStatus();
}

}  // namespace ogskel

namespace ogskel::client_internal {

void StartSkeletonizeCall(Client::Impl* impl, PointCloudView cloud, v1::JobOptions options,
                          CallOptions call, SkeletonCallback done) {
  auto c = std::make_shared<Call>(impl, cloud, std::move(options), std::move(call),
                                  std::move(done));
  c->Start();
}

}  // namespace ogskel::client_internal
