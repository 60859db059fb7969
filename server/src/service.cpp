#include "service.h"

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "grpc/grpc.h"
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

  // `slot` is the peer's upload slot, given back when the upload ends;
  // `on_idle` runs (on the watchdog's thread) when the upload stalls.
  CallCore(SkeletonizerService* service, grpc::CallbackServerContext* ctx, PeerUploads::Slot slot,
           std::function<void()> on_idle)
      : service_(service),
        ctx_(ctx),
        job_(service->NewJob()),
        peer_(ctx->peer()),
        start_(std::chrono::steady_clock::now()),
        watch_(service->watchdog()->Start(std::move(on_idle))),
        slot_(std::move(slot)) {}

  SkeletonizerService* service() const { return service_; }
  Job& job() { return *job_; }

  // EndWatch stops the watchdog watching the upload; once it returns no
  // on_idle runs. OnDone's first act, before the reactor is deleted.
  void EndWatch() { watch_->End(); }

  // BeginApply is called by a read reaction that got a message: false when
  // the call was finished meanwhile (the message is then dropped).
  bool BeginApply() { return Transition(Upload::kReceiving, Upload::kApplying); }
  // EndApply: true when the next read may start (the upload made progress);
  // false when the call was finished while the message was applied.
  // ApplyFailed: the message was refused, the caller ends the upload.
  bool EndApply() {
    // Still kApplying, so nothing ends the watch while its progress is noted.
    watch_->Progress();
    return Transition(Upload::kApplying, Upload::kReceiving);
  }
  void ApplyFailed() { Transition(Upload::kApplying, Upload::kEnded); }
  // StreamEnded is called by the read reaction that got no message: false
  // when the call was finished meanwhile.
  bool StreamEnded() { return Transition(Upload::kReceiving, Upload::kEnded); }
  // IdleEnded is called by the watchdog: true when the upload was waiting
  // for a message (none being applied), which it then ends.
  bool IdleEnded() { return Transition(Upload::kReceiving, Upload::kEnded); }

  // ReadFailed: the stream did not end by the client's half-close but broke
  // in the transport (a cancel, the deadline, the drain, a lost connection);
  // gRPC's own flag, read before the cancellation is reported.
  bool ReadFailed() const { return grpc_call_failed_before_recv_message(ctx_->c_call()) != 0; }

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

  // EndOfStream checks the upload once the stream has ended cleanly (as far
  // as the call can tell: see UploadReactor::OnSendInitialMetadataDone). A
  // read cut short by the deadline can look clean: an incomplete upload past
  // the deadline is the deadline's doing, not a malformed stream.
  absl::Status EndOfStream() {
    absl::Status s = job_->EndUpload();
    if (!s.ok() && CancelledByDeadline(ctx_->deadline())) return CancelStatus();
    return s;
  }

  // CutStatus is what the client of a call cut short without a transport
  // failure got: gRPC ends a call by itself when a message exceeds
  // --max-message-bytes (RESOURCE_EXHAUSTED), and so does the deadline or
  // the drain. Remembered, for the cancellation that follows.
  absl::Status CutStatus() {
    absl::Status cut = CancelStatus();
    if (cut.code() == absl::StatusCode::kCancelled) {
      cut = absl::ResourceExhaustedError(absl::StrFormat(
          "the upload was cut short: a request message was larger than "
          "--max-message-bytes=%d (gRPC refuses it; ServerInfo.limits.max_message_bytes)",
          service_->options().max_message_bytes));
    }
    std::lock_guard<std::mutex> lock(mu_);
    cut_ = cut;
    return cut;
  }

  // Submit hands the job to the pool; returns the queue position. Not OK
  // when the pool refuses it or the call was finished meanwhile; the caller
  // then finishes the call (FailUpload).
  absl::StatusOr<std::uint32_t> Submit(Job::DoneFn done, Job::ProgressFn progress) {
    job_->Prepare(std::move(done), std::move(progress), ctx_->deadline());
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (upload_ != Upload::kEnded || cancelled_) return CancelStatus();
      upload_ = Upload::kSubmitted;
    }
    EndUpload();
    absl::StatusOr<std::uint32_t> position = service_->pool()->Submit(job_);
    if (!position.ok()) {
      // Never queued: the caller finishes the call, not the job.
      Transition(Upload::kSubmitted, Upload::kEnded);
      queue_full_ = position.status().code() == absl::StatusCode::kResourceExhausted;
    }
    return position;
  }

  // Cancel reacts to OnCancel: a submitted job is cancelled (it then
  // finishes the call). An upload is left to the reaction it has pending (a
  // read, the headers, or the one running), which fails now and finishes the
  // call: only the failed read tells a client's cancel from gRPC cutting the
  // call itself (an oversized message), and OnCancel may come before it.
  void Cancel() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      cancelled_ = true;
      if (upload_ != Upload::kSubmitted) return;
    }
    if (service_->pool()->Remove(job_.get())) {
      job_->Drop(CancelStatus());
    } else {
      job_->Cancel();
    }
  }

  // cancelled: OnCancel has come.
  bool cancelled() const {
    std::lock_guard<std::mutex> lock(mu_);
    return cancelled_;
  }

  // CancelStatus is what the client of a cancelled call got: gRPC does not
  // say who cancelled, so it is told from the deadline, the drain and what
  // the call saw.
  absl::Status CancelStatus() const {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (cut_) return *cut_;
    }
    if (CancelledByDeadline(ctx_->deadline())) {
      return absl::DeadlineExceededError("the call's deadline passed");
    }
    if (service_->DrainCutCalls()) {
      return absl::UnavailableError(
          "the server shut down before the call ended (--drain-seconds passed)");
    }
    return absl::CancelledError("the client cancelled the call");
  }

  void set_stats(const SkeletonStats& stats) { stats_ = stats; }

  // BeginFinish returns false when the call was already finished; otherwise
  // it logs and counts the job and the caller must call Finish() (its last
  // act).
  bool BeginFinish(const absl::Status& finish_with) {
    bool submitted;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (upload_ == Upload::kFinished) return false;
      submitted = upload_ == Upload::kSubmitted;
      upload_ = Upload::kFinished;
    }
    EndUpload();
    // Logged and counted as the client sees it: once the call is cancelled
    // gRPC has sent the client its own code, and Finish() changes nothing.
    const absl::Status status = ctx_->IsCancelled() ? CancelStatus() : finish_with;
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
  // EndUpload gives the peer's upload slot back and stops the watchdog (not
  // under mu_: End() may wait for an on_idle that takes it).
  void EndUpload() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      slot_.Release();
    }
    watch_->End();
  }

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
  const std::unique_ptr<UploadWatchdog::Watch> watch_;

  mutable std::mutex mu_;
  Upload upload_ ABSL_GUARDED_BY(mu_) = Upload::kReceiving;
  PeerUploads::Slot slot_ ABSL_GUARDED_BY(mu_);
  std::optional<absl::Status> cut_ ABSL_GUARDED_BY(mu_);  // see CutStatus
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
};

void FillResponse(const Skeleton& skeleton, const Job& job, v1::SkeletonizeResponse* response) {
  v1::ToProto(skeleton, job.origin(), response);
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
      if (core_.ReadFailed()) return FailUpload(core_.CancelStatus());
      // The stream looks ended by the client, but gRPC also ends it so when
      // it cuts the call itself (a message over --max-message-bytes): then
      // the points so far are not the cloud. A cancellation seen already
      // says so; else sending the headers tells the two apart, since that
      // fails on a call that is cut.
      if (core_.cancelled()) return FailUpload(core_.CutStatus());
      this->StartSendInitialMetadata();
      return;
    }
    if (!core_.BeginApply()) return;
    if (absl::Status s = core_.OnMessage(request_); !s.ok()) {
      core_.ApplyFailed();
      return FailUpload(s);
    }
    if (core_.EndApply()) this->StartRead(&request_);
  }

  void OnSendInitialMetadataDone(bool ok) override {
    if (!ok) return FailUpload(core_.CutStatus());
    if (absl::Status s = core_.EndOfStream(); !s.ok()) return FailUpload(s);
    UploadComplete();
  }

  void OnCancel() override { core_.Cancel(); }

  void OnDone() override {
    core_.EndWatch();
    SkeletonizerService* service = core_.service();
    delete this;
    service->CallDone();
  }

 protected:
  UploadReactor(SkeletonizerService* service, grpc::CallbackServerContext* ctx,
                PeerUploads::Slot slot)
      : core_(service, ctx, std::move(slot), [this] { OnUploadIdle(); }) {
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
  // On the watchdog's thread: the upload sent nothing for the idle timeout.
  void OnUploadIdle() {
    if (!core_.IdleEnded()) return;  // a message is being applied, or it ended
    core_.service()->metrics()->UploadIdle();
    const double seconds =
        std::chrono::duration<double>(core_.service()->options().upload_idle_timeout).count();
    FailUpload(absl::DeadlineExceededError(absl::StrFormat(
        "the upload sent nothing for %g s (--upload-idle-timeout=%g): the call is ended and "
        "its memory freed",
        seconds, seconds)));
  }

  SkeletonizeRequest request_;
};

// SkeletonizeReactor serves Skeletonize: read the upload, run, answer.
class SkeletonizeReactor final : public UploadReactor<grpc::ServerReadReactor<SkeletonizeRequest>> {
 public:
  SkeletonizeReactor(SkeletonizerService* service, grpc::CallbackServerContext* ctx,
                     PeerUploads::Slot slot, v1::SkeletonizeResponse* response)
      : UploadReactor(service, ctx, std::move(slot)), response_(response) {}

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
  StreamReactor(SkeletonizerService* service, grpc::CallbackServerContext* ctx,
                PeerUploads::Slot slot)
      : UploadReactor(service, ctx, std::move(slot)) {}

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
  // under mu_ and taken last. With nothing to do here (a write in flight),
  // the reactor may be gone as soon as mu_ is released: that write's
  // OnWriteDone, on a gRPC thread, now sees the job done and may finish the
  // call (OnDone deletes the reactor), so not even a member function is
  // called then. With a write or the finish to start, the reactor lives until
  // it is started: no one else finishes a call with a write in flight, or one
  // that is kFinished.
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
    if (step == Step::kNone) return;
    TakeStep(step, finish_with);
  }

  // Pump starts the next write, or finishes the call when all is written.
  // From a reaction, or from the worker while the job runs (the call cannot
  // finish before the job has).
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
    : options_(options),
      pool_(pool),
      budget_(budget),
      metrics_(metrics),
      watchdog_(options.upload_idle_timeout),
      peer_uploads_(options.max_uploads_per_peer) {}

void SkeletonizerService::BeginDrain(std::chrono::system_clock::time_point deadline) {
  drain_deadline_.store(deadline.time_since_epoch().count());
}

bool SkeletonizerService::DrainCutCalls() const {
  return std::chrono::system_clock::now().time_since_epoch().count() >= drain_deadline_.load();
}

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
    // A misconfigured or hostile client can make thousands of these a
    // second: a few per reason and window, and a count of the rest.
    LogLine(LogLevel::kWarn, "auth")
        .RateLimited(absl::StrCat("auth ", status.message()))
        .Str("method", method)
        .Str("peer", context->peer())
        .Str("code", absl::StatusCodeToString(status.code()))
        .Str("message", std::string(status.message()));
  }
  return status;
}

absl::StatusOr<PeerUploads::Slot> SkeletonizerService::AcquireUploadSlot(
    grpc::CallbackServerContext* context, const char* method) {
  absl::StatusOr<PeerUploads::Slot> slot = peer_uploads_.Acquire(context->peer());
  if (!slot.ok()) {
    LogLine(LogLevel::kWarn, "peer_limit")
        .RateLimited(absl::StrCat("peer_limit ", PeerHost(context->peer())))
        .Str("method", method)
        .Str("peer", context->peer())
        .Str("code", absl::StatusCodeToString(slot.status().code()))
        .Str("message", std::string(slot.status().message()));
  }
  return slot;
}

grpc::ServerReadReactor<SkeletonizeRequest>* SkeletonizerService::Skeletonize(
    grpc::CallbackServerContext* context, v1::SkeletonizeResponse* response) {
  using Rejected = RejectedReactor<grpc::ServerReadReactor<SkeletonizeRequest>>;
  if (absl::Status s = Authenticate(context, "Skeletonize"); !s.ok()) {
    return new Rejected(s, metrics_);
  }
  absl::StatusOr<PeerUploads::Slot> slot = AcquireUploadSlot(context, "Skeletonize");
  if (!slot.ok()) return new Rejected(slot.status(), metrics_);
  return new SkeletonizeReactor(this, context, std::move(*slot), response);
}

grpc::ServerBidiReactor<SkeletonizeRequest, SkeletonizeEvent>*
SkeletonizerService::SkeletonizeStream(grpc::CallbackServerContext* context) {
  using Rejected = RejectedReactor<grpc::ServerBidiReactor<SkeletonizeRequest, SkeletonizeEvent>>;
  if (absl::Status s = Authenticate(context, "SkeletonizeStream"); !s.ok()) {
    return new Rejected(s, metrics_);
  }
  absl::StatusOr<PeerUploads::Slot> slot = AcquireUploadSlot(context, "SkeletonizeStream");
  if (!slot.ok()) return new Rejected(slot.status(), metrics_);
  return new StreamReactor(this, context, std::move(*slot));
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
