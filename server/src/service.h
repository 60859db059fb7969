// service.h: the ogskel.v1.Skeletonizer service on gRPC's callback API. The
// reactors only move bytes and validate the stream; jobs run on the
// WorkerPool.
#pragma once

#include <atomic>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "absl/base/thread_annotations.h"
#include "auth.h"
#include "grpcpp/grpcpp.h"
#include "job.h"
#include "metrics.h"
#include "peer_uploads.h"
#include "upload_watchdog.h"
#include "job_limits.h"
#include "ogskel/server/options.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "worker_pool.h"

namespace ogskel::server {

class SkeletonizerService final : public v1::Skeletonizer::CallbackService {
 public:
  // `pool`, `budget` and `metrics` outlive the service; `options` is copied.
  SkeletonizerService(const ServerOptions& options, WorkerPool* pool, MemoryBudget* budget,
                      Metrics* metrics);

  grpc::ServerReadReactor<v1::SkeletonizeRequest>* Skeletonize(
      grpc::CallbackServerContext* context, v1::SkeletonizeResponse* response) override;
  grpc::ServerBidiReactor<v1::SkeletonizeRequest, v1::SkeletonizeEvent>* SkeletonizeStream(
      grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* GetServerInfo(grpc::CallbackServerContext* context,
                                          const v1::GetServerInfoRequest* request,
                                          v1::ServerInfo* response) override;

  // RequireToken makes every call of the service (not health) carry
  // `authorization: Bearer <token>`; without it, or with a wrong one, the
  // call ends at once with UNAUTHENTICATED, before any of its upload is read.
  // Call before the server starts.
  void RequireToken(BearerAuth auth) { auth_.emplace(std::move(auth)); }

  // Authenticate checks the call's token (OK when none is required) and logs
  // a refusal, rate-limited: the peer and the reason, never the header. For
  // the reflection service too.
  absl::Status Authenticate(grpc::CallbackServerContext* context, const char* method) const;

  // BeginDrain tells the service that the server drains until `deadline`:
  // calls gRPC cancels from then on were cut by the drain (their clients get
  // UNAVAILABLE), not by their clients.
  void BeginDrain(std::chrono::system_clock::time_point deadline);
  // DrainCutCalls: the drain's deadline has passed.
  bool DrainCutCalls() const;

  // WaitForCalls blocks until every Skeletonize* call has finished (OnDone).
  void WaitForCalls();
  // calls is the number of Skeletonize* calls being served (not yet OnDone).
  std::uint64_t calls() const;

  // For the reactors.
  std::shared_ptr<Job> NewJob();
  WorkerPool* pool() const { return pool_; }
  Metrics* metrics() const { return metrics_; }
  const ServerOptions& options() const { return options_; }
  UploadWatchdog* watchdog() { return &watchdog_; }
  void CallStarted();
  void CallDone();

 private:
  // AcquireUploadSlot takes the peer's upload slot (--max-uploads-per-peer)
  // and logs a refusal, rate-limited.
  absl::StatusOr<PeerUploads::Slot> AcquireUploadSlot(grpc::CallbackServerContext* context,
                                                      const char* method);

  const ServerOptions options_;
  WorkerPool* const pool_;
  MemoryBudget* const budget_;
  Metrics* const metrics_;
  std::optional<BearerAuth> auth_;  // set before the server starts
  UploadWatchdog watchdog_;
  PeerUploads peer_uploads_;
  std::atomic<std::uint64_t> next_job_{1};
  // The drain's deadline, system_clock ticks; max = not draining.
  std::atomic<std::int64_t> drain_deadline_{INT64_MAX};
  mutable std::mutex mu_;
  std::condition_variable calls_cv_;
  int calls_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace ogskel::server
