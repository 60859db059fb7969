#include "service.h"

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "logging.h"
#include "ogskel/server/server.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/status_mapping.h"

namespace ogskel::server {
namespace {

using v1::SkeletonizeEvent;
using v1::SkeletonizeRequest;

// CallCore is what both Skeletonize reactors share: the job and its upload,
// submission to the pool, cancellation and the once-only finish with its log
// line.
//
// Lifetime rule: once a job is submitted, only the job's DoneFn finishes the
// call, so the reactor outlives every callback the job makes. Cancellation of
// a submitted job therefore goes through the pool (Remove -> Drop) or the
// job's RunControl, never straight to Finish().
class CallCore {
 public:
  // Upload is where the call stands (mu_). Messages are applied only in
  // kApplying, by the one read reaction running, so the job's buffer may be
  // released in any other state but kApplying and kSubmitted.
  enum class Upload {
    kReceiving,  // a read is pending
    kApplying,   // a read reaction applies a message
    kEnded,      // the stream ended (or broke); being checked before Submit
    kSubmitted,  // the job is in the pool: its DoneFn finishes the call
    kFinished,   // decided: BeginFinish has run (or is about to)
  };

  CallCore(SkeletonizerService* service, grpc::CallbackServerContext* ctx)
      : service_(service),
        ctx_(ctx),
        job_(service->NewJob()),
        peer_(ctx->peer()),
        start_(std::chrono::steady_clock::now()) {}

  SkeletonizerService* service() const { return service_; }
  Job& job() { return *job_; }

  // BeginApply is called by a read reaction that got a message: false when
  // the call was finished meanwhile (the message is then dropped).
  bool BeginApply() { return Transition(Upload::kReceiving, Upload::kApplying); }
  // EndApply: true when the next read may start; false when the call was
  // finished while the message was applied. ApplyFailed: the message was
  // refused, the caller ends the upload.
  bool EndApply() { return Transition(Upload::kApplying, Upload::kReceiving); }
  void ApplyFailed() { Transition(Upload::kApplying, Upload::kEnded); }
  // StreamEnded is called by the read reaction that got no message: false
  // when the call was finished meanwhile.
  bool StreamEnded() { return Transition(Upload::kReceiving, Upload::kEnded); }

  // OnMessage applies one request; the first JobOptions also check that the
  // queue has room, so a busy server refuses before the upload.
  absl::Status OnMessage(const SkeletonizeRequest& request) {
    const bool had_options = job_->has_options();
    const std::uint64_t points_before = job_->points();
    absl::Status s = job_->Add(request);
    service_->metrics()->Received(job_->points() - points_before, request.ByteSizeLong());
    if (s.ok() && !had_options && job_->has_options()) {
      s = service_->pool()->CheckCapacity();
      if (!s.ok()) queue_full_ = true;
    }
    return s;
  }

  // EndOfStream checks the upload once the stream has ended: complete,
  // unless the call was cancelled. A read cut short by the deadline can
  // arrive before IsCancelled() turns true: an incomplete upload past the
  // deadline is the deadline's doing, not a malformed stream.
  absl::Status EndOfStream() {
    if (ctx_->IsCancelled()) return CancelStatus();
    absl::Status s = job_->EndUpload();
    if (!s.ok() && CancelledByDeadline(ctx_->deadline())) return CancelStatus();
    return s;
  }

  // Submit hands the job to the pool; returns the queue position. Not OK
  // when the pool refuses it or the call was finished meanwhile; the caller
  // then finishes the call (FailUpload).
  absl::StatusOr<std::uint32_t> Submit(Job::DoneFn done, Job::ProgressFn progress) {
    job_->Prepare(std::move(done), std::move(progress), ctx_->deadline());
    if (!Transition(Upload::kEnded, Upload::kSubmitted)) return CancelStatus();
    absl::StatusOr<std::uint32_t> position = service_->pool()->Submit(job_);
    if (!position.ok()) {
      // Never queued: the caller finishes the call, not the job.
      Transition(Upload::kSubmitted, Upload::kEnded);
      queue_full_ = position.status().code() == absl::StatusCode::kResourceExhausted;
    }
    return position;
  }

  // Cancel reacts to OnCancel. True: nothing was submitted, the caller
  // finishes the call now. False: the job will finish it, or the call is
  // finished already.
  bool Cancel() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (upload_ == Upload::kFinished) return false;
      if (upload_ != Upload::kSubmitted) return true;
    }
    if (service_->pool()->Remove(job_.get())) {
      job_->Drop(CancelStatus());
    } else {
      job_->Cancel();
    }
    return false;
  }

  absl::Status CancelStatus() const {
    if (CancelledByDeadline(ctx_->deadline())) {
      return absl::DeadlineExceededError("the call's deadline passed");
    }
    return absl::CancelledError("the client cancelled the call");
  }

  void set_stats(const SkeletonStats& stats) { stats_ = stats; }

  // BeginFinish returns false when the call was already finished; otherwise
  // it logs and counts the job and the caller must call Finish() (its last
  // act).
  bool BeginFinish(const absl::Status& status) {
    bool submitted;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (upload_ == Upload::kFinished) return false;
      submitted = upload_ == Upload::kSubmitted;
      upload_ = Upload::kFinished;
    }
    if (queue_full_ && status.code() == absl::StatusCode::kResourceExhausted) {
      // Adaptive (see WorkerPool::RetryHint): a fixed hint is too long for
      // short jobs (clients idle while workers free up) and too short for
      // long ones.
      ctx_->AddTrailingMetadata("grpc-retry-pushback-ms",
                                std::to_string(service_->pool()->RetryHint().count()));
    }
    Log(status);
    // A submitted job only finishes the call from its DoneFn, after its queue
    // time is final. Counted before Finish(), so a client that has its answer
    // finds it counted.
    service_->metrics()->JobFinished(
        v1::ToGrpcStatus(status).error_code(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(),
        submitted ? job_->seconds_queued() : -1.0);
    return true;
  }

 private:
  // Transition moves the upload from `from` to `to`; false (and no change)
  // when it is elsewhere.
  bool Transition(Upload from, Upload to) {
    std::lock_guard<std::mutex> lock(mu_);
    if (upload_ != from) return false;
    upload_ = to;
    return true;
  }

  void Log(const absl::Status& status) {
    LogLevel level = LogLevel::kInfo;
    switch (status.code()) {
      case absl::StatusCode::kOk:
      case absl::StatusCode::kCancelled:
      case absl::StatusCode::kInvalidArgument:
        break;
      case absl::StatusCode::kInternal:
      case absl::StatusCode::kUnknown:
        level = LogLevel::kError;
        break;
      default:
        level = LogLevel::kWarn;
    }
    LogLine line(level, "job");
    line.Str("id", job_->id())
        .Str("client_id", job_->client_job_id())
        .Str("peer", peer_)
        .Num("points", job_->points())
        .Str("code", absl::StatusCodeToString(status.code()))
        .Num("upload_s", job_->seconds_upload())
        .Num("queued_s", job_->seconds_queued())
        .Num("run_s", job_->seconds_run());
    if (stats_) {
      line.Num("validate_s", stats_->seconds_validate)
          .Num("octree_s", stats_->seconds_octree)
          .Num("graph_s", stats_->seconds_graph)
          .Num("reduce_s", stats_->seconds_reduce)
          .Num("refine_s", stats_->seconds_refine)
          .Num("nodes", stats_->skeleton_nodes)
          .Num("edges", stats_->skeleton_edges);
    }
    if (!status.ok()) line.Str("message", std::string(status.message()));
  }

  SkeletonizerService* const service_;
  grpc::CallbackServerContext* const ctx_;
  const std::shared_ptr<Job> job_;
  const std::string peer_;
  const std::chrono::steady_clock::time_point start_;
  std::optional<SkeletonStats> stats_;  // set on the thread that finishes
  bool queue_full_ = false;             // likewise

  std::mutex mu_;
  Upload upload_ ABSL_GUARDED_BY(mu_) = Upload::kReceiving;
};

void FillResponse(const Skeleton& skeleton, const Job& job, v1::SkeletonizeResponse* response) {
  v1::ToProto(skeleton, response);
  response->set_job_id(job.id());
  response->mutable_stats()->set_seconds_upload(job.seconds_upload());
  response->mutable_stats()->set_seconds_queued(job.seconds_queued());
}

// UploadReactor is the part both Skeletonize reactors share: the read loop
// of the upload, its end, cancellation and the one finish. `Base` is gRPC's
// ServerReadReactor or ServerBidiReactor; the derived reactor submits the
// job in UploadComplete() and finishes the call once it is done.
template <typename Base>
class UploadReactor : public Base {
 public:
  void OnReadDone(bool ok) override {
    if (!ok) {
      if (!core_.StreamEnded()) return;  // finished meanwhile
      if (absl::Status s = core_.EndOfStream(); !s.ok()) return FailUpload(s);
      UploadComplete();
      return;
    }
    if (!core_.BeginApply()) return;
    if (absl::Status s = core_.OnMessage(request_); !s.ok()) {
      core_.ApplyFailed();
      return FailUpload(s);
    }
    if (core_.EndApply()) this->StartRead(&request_);
  }

  void OnCancel() override {
    if (core_.Cancel()) FinishOnce(core_.CancelStatus());  // not submitted: nothing written
  }

  void OnDone() override {
    SkeletonizerService* service = core_.service();
    delete this;
    service->CallDone();
  }

 protected:
  UploadReactor(SkeletonizerService* service, grpc::CallbackServerContext* ctx)
      : core_(service, ctx) {
    service->CallStarted();
    this->StartRead(&request_);
  }

  // UploadComplete is called once the whole upload is read and valid: the
  // derived reactor submits the job (FailUpload if that fails).
  virtual void UploadComplete() = 0;

  // FinishOnce finishes the call unless that happened already; the caller's
  // last act (the reactor may be gone once it returns).
  void FinishOnce(const absl::Status& status) {
    if (core_.BeginFinish(status)) this->Finish(v1::ToGrpcStatus(status));
  }

  // FailUpload ends a call whose job was never submitted, from a reaction in
  // which no message is being applied: the budget is freed before the client
  // sees the error, not only when the reactor is deleted.
  void FailUpload(const absl::Status& status) {
    core_.job().ReleasePoints();
    FinishOnce(status);
  }

  CallCore core_;

 private:
  SkeletonizeRequest request_;
};

// SkeletonizeReactor serves Skeletonize: read the upload, run, answer.
class SkeletonizeReactor final : public UploadReactor<grpc::ServerReadReactor<SkeletonizeRequest>> {
 public:
  SkeletonizeReactor(SkeletonizerService* service, grpc::CallbackServerContext* ctx,
                     v1::SkeletonizeResponse* response)
      : UploadReactor(service, ctx), response_(response) {}

 private:
  void UploadComplete() override {
    absl::StatusOr<std::uint32_t> position =
        core_.Submit([this](absl::StatusOr<Skeleton> r) { OnJobDone(std::move(r)); }, nullptr);
    if (!position.ok()) FailUpload(position.status());
    // Otherwise the job finishes the call.
  }

  // On a worker thread (or where the job was dropped).
  void OnJobDone(absl::StatusOr<Skeleton> result) {
    if (result.ok()) {
      FillResponse(*result, core_.job(), response_);
      core_.set_stats(result->stats);
    }
    FinishOnce(result.status());
  }

  v1::SkeletonizeResponse* const response_;
};

// StreamReactor serves SkeletonizeStream: as Skeletonize, with accepted and
// progress events. One write is in flight at a time; progress is coalesced
// (only the latest pending one is sent).
class StreamReactor final
    : public UploadReactor<grpc::ServerBidiReactor<SkeletonizeRequest, SkeletonizeEvent>> {
 public:
  StreamReactor(SkeletonizerService* service, grpc::CallbackServerContext* ctx)
      : UploadReactor(service, ctx) {}

  void OnWriteDone(bool ok) override {
    absl::Status finish_with;
    Step step;
    {
      std::lock_guard<std::mutex> lock(mu_);
      write_in_flight_ = false;
      if (ok) {
        step = NextStepLocked(&finish_with);
      } else if (state_ == State::kRunning) {
        // The client is gone (OnCancel cancels the job): nothing more is
        // written, and the call finishes once the job has.
        state_ = State::kBroken;
        step = Step::kNone;
      } else {
        state_ = State::kFinished;  // the job is done: finish now
        step = Step::kFinish;
        finish_with = BrokenStatus();
      }
    }
    TakeStep(step, finish_with);
  }

 private:
  // State is where the stream of events stands (mu_).
  enum class State {
    kUploading,  // nothing to write yet
    kRunning,    // the job is queued or running: accepted and progress go out
    kBroken,     // a write failed while the job ran: finish when it is done
    kJobDone,    // the result or error is known: write what is left, then finish
    kFinished,   // Finish() is called (or about to be)
  };
  // Step is what to do next, outside mu_.
  enum class Step { kNone, kWrite, kFinish };

  void UploadComplete() override {
    absl::Status error;
    {
      // Held across Submit so that `accepted` is queued before any event of
      // the job (whose callbacks take mu_).
      std::lock_guard<std::mutex> lock(mu_);
      absl::StatusOr<std::uint32_t> position = core_.Submit(
          [this](absl::StatusOr<Skeleton> r) { OnJobDone(std::move(r)); },
          [this](Phase phase, double fraction) { OnProgress(phase, fraction); });
      if (position.ok()) {
        SkeletonizeEvent event;
        event.mutable_accepted()->set_queue_position(*position);
        event.mutable_accepted()->set_job_id(core_.job().id());
        accepted_ = std::move(event);
        state_ = State::kRunning;
      } else {
        error = position.status();
      }
    }
    if (!error.ok()) return FailUpload(error);  // nothing was written yet
    Pump();
  }

  // On the worker thread.
  void OnProgress(Phase phase, double fraction) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (state_ != State::kRunning) return;
      if (phase == last_phase_ && fraction < 1.0 && fraction < last_fraction_ + 0.01) return;
      last_phase_ = phase;
      last_fraction_ = fraction;
      SkeletonizeEvent event;
      event.mutable_progress()->set_phase(v1::ToProto(phase));
      event.mutable_progress()->set_fraction(fraction);
      progress_ = std::move(event);
    }
    Pump();
  }

  // On a worker thread (or where the job was dropped). The step is decided
  // under mu_ and taken last: once it is, a write completing on a gRPC
  // thread may finish the call, and OnDone delete the reactor.
  void OnJobDone(absl::StatusOr<Skeleton> result) {
    std::optional<SkeletonizeEvent> event;
    if (result.ok()) {
      event.emplace();
      FillResponse(*result, core_.job(), event->mutable_result());
      core_.set_stats(result->stats);
    }
    absl::Status finish_with;
    Step step;
    {
      std::lock_guard<std::mutex> lock(mu_);
      progress_.reset();
      if (event) {
        result_ = std::move(event);
      } else {
        final_status_ = result.status();
      }
      state_ = state_ == State::kBroken ? State::kFinished : State::kJobDone;
      if (state_ == State::kFinished) {
        step = Step::kFinish;
        finish_with = BrokenStatus();
      } else {
        step = NextStepLocked(&finish_with);
      }
    }
    TakeStep(step, finish_with);
  }

  // Pump starts the next write, or finishes the call when all is written.
  void Pump() {
    absl::Status finish_with;
    Step step;
    {
      std::lock_guard<std::mutex> lock(mu_);
      step = NextStepLocked(&finish_with);
    }
    TakeStep(step, finish_with);
  }

  Step NextStepLocked(absl::Status* finish_with) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (write_in_flight_) return Step::kNone;
    std::optional<SkeletonizeEvent>* next = nullptr;
    switch (state_) {
      case State::kUploading:
      case State::kBroken:
      case State::kFinished:
        return Step::kNone;
      case State::kRunning:
      case State::kJobDone:
        if (accepted_) {
          next = &accepted_;
        } else if (progress_) {
          next = &progress_;
        } else if (result_) {
          next = &result_;
        }
        break;
    }
    if (next != nullptr) {
      write_ = std::move(**next);
      next->reset();
      write_in_flight_ = true;
      return Step::kWrite;
    }
    if (state_ != State::kJobDone) return Step::kNone;
    state_ = State::kFinished;
    *finish_with = final_status_;  // OK once the result is written
    return Step::kFinish;
  }

  absl::Status BrokenStatus() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return final_status_.ok() ? absl::CancelledError("the stream broke") : final_status_;
  }

  // Outside mu_, and the caller's last act: a reaction may run inline, and
  // Finish() may let OnDone delete the reactor.
  void TakeStep(Step step, const absl::Status& finish_with) {
    if (step == Step::kWrite) {
      StartWrite(&write_);
    } else if (step == Step::kFinish) {
      FinishOnce(finish_with);
    }
  }

  SkeletonizeEvent write_;  // the write in flight; only touched when none is

  std::mutex mu_;
  State state_ ABSL_GUARDED_BY(mu_) = State::kUploading;
  bool write_in_flight_ ABSL_GUARDED_BY(mu_) = false;
  absl::Status final_status_ ABSL_GUARDED_BY(mu_);  // the job's error, if any
  // Pending events: written in this order, one at a time.
  std::optional<SkeletonizeEvent> accepted_ ABSL_GUARDED_BY(mu_);
  std::optional<SkeletonizeEvent> progress_ ABSL_GUARDED_BY(mu_);
  std::optional<SkeletonizeEvent> result_ ABSL_GUARDED_BY(mu_);
  Phase last_phase_ ABSL_GUARDED_BY(mu_) = Phase::kValidate;
  double last_fraction_ ABSL_GUARDED_BY(mu_) = -1.0;
};

// RejectedReactor ends a Skeletonize* call at once with `status` and reads
// nothing: a refused client's upload is never buffered. A refused job is
// still a job to the operator: counted by its code, without a queue wait,
// before Finish() (as BeginFinish does).
template <typename Reactor>
class RejectedReactor final : public Reactor {
 public:
  RejectedReactor(const absl::Status& status, Metrics* metrics) {
    const grpc::Status grpc_status = v1::ToGrpcStatus(status);
    metrics->JobFinished(grpc_status.error_code(), 0.0, -1.0);
    this->Finish(grpc_status);
  }
  void OnDone() override { delete this; }
};

}  // namespace

SkeletonizerService::SkeletonizerService(const ServerOptions& options, WorkerPool* pool,
                                         MemoryBudget* budget, Metrics* metrics)
    : options_(options), pool_(pool), budget_(budget), metrics_(metrics) {}

std::shared_ptr<Job> SkeletonizerService::NewJob() {
  return std::make_shared<Job>(absl::StrCat("job-", next_job_.fetch_add(1)),
                               JobLimits{options_.max_points, budget_}, options_.skeletonize);
}

void SkeletonizerService::CallStarted() {
  std::lock_guard<std::mutex> lock(mu_);
  ++calls_;
}

void SkeletonizerService::CallDone() {
  std::lock_guard<std::mutex> lock(mu_);
  if (--calls_ == 0) calls_cv_.notify_all();
}

std::uint64_t SkeletonizerService::calls() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<std::uint64_t>(calls_);
}

void SkeletonizerService::WaitForCalls() {
  std::unique_lock<std::mutex> lock(mu_);
  calls_cv_.wait(lock, [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return calls_ == 0; });
}

absl::Status SkeletonizerService::Authenticate(grpc::CallbackServerContext* context,
                                               const char* method) const {
  if (!auth_) return absl::OkStatus();
  // Header names arrive lower-cased; a repeated header counts by its first
  // value (gRPC joins nothing for us).
  std::optional<std::string_view> authorization;
  const auto& metadata = context->client_metadata();
  if (auto it = metadata.find("authorization"); it != metadata.end()) {
    authorization.emplace(it->second.data(), it->second.size());
  }
  absl::Status status = auth_->Check(authorization);
  if (!status.ok()) {
    LogLine(LogLevel::kWarn, "auth")
        .Str("method", method)
        .Str("peer", context->peer())
        .Str("code", absl::StatusCodeToString(status.code()))
        .Str("message", std::string(status.message()));
  }
  return status;
}

grpc::ServerReadReactor<SkeletonizeRequest>* SkeletonizerService::Skeletonize(
    grpc::CallbackServerContext* context, v1::SkeletonizeResponse* response) {
  if (absl::Status s = Authenticate(context, "Skeletonize"); !s.ok()) {
    return new RejectedReactor<grpc::ServerReadReactor<SkeletonizeRequest>>(s, metrics_);
  }
  return new SkeletonizeReactor(this, context, response);
}

grpc::ServerBidiReactor<SkeletonizeRequest, SkeletonizeEvent>*
SkeletonizerService::SkeletonizeStream(grpc::CallbackServerContext* context) {
  if (absl::Status s = Authenticate(context, "SkeletonizeStream"); !s.ok()) {
    return new RejectedReactor<grpc::ServerBidiReactor<SkeletonizeRequest, SkeletonizeEvent>>(
        s, metrics_);
  }
  return new StreamReactor(this, context);
}

grpc::ServerUnaryReactor* SkeletonizerService::GetServerInfo(
    grpc::CallbackServerContext* context, const v1::GetServerInfoRequest* /*request*/,
    v1::ServerInfo* response) {
  if (absl::Status s = Authenticate(context, "GetServerInfo"); !s.ok()) {
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(v1::ToGrpcStatus(s));
    return reactor;
  }
  response->set_version(Version());
  v1::Limits* limits = response->mutable_limits();
  limits->set_max_points(options_.max_points);
  limits->set_max_message_bytes(options_.max_message_bytes);
  limits->set_memory_budget_bytes(budget_->limit());
  response->set_workers(static_cast<std::uint32_t>(pool_->workers()));
  response->set_queue_depth(static_cast<std::uint32_t>(pool_->queue_depth()));
  response->set_queued(pool_->queued());
  response->set_running(pool_->running());
  response->set_memory_used_bytes(budget_->used());
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

}  // namespace ogskel::server
