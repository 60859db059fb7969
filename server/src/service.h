// service.h: the ogskel.v1.Skeletonizer service on gRPC's callback API. The
// reactors only move bytes and validate the stream; jobs run on the
// WorkerPool.
#pragma once

#include <atomic>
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

  // RequireToken makes every call of the service (not health, not
  // reflection) carry `authorization: Bearer <token>`; without it, or with a
  // wrong one, the call ends at once with UNAUTHENTICATED, before any of its
  // upload is read. Call before the server starts.
  void RequireToken(BearerAuth auth) { auth_.emplace(std::move(auth)); }

  // WaitForCalls blocks until every Skeletonize* call has finished (OnDone).
  void WaitForCalls();
  // calls is the number of Skeletonize* calls being served (not yet OnDone).
  std::uint64_t calls() const;

  // For the reactors.
  std::shared_ptr<Job> NewJob();
  WorkerPool* pool() const { return pool_; }
  Metrics* metrics() const { return metrics_; }
  void CallStarted();
  void CallDone();

 private:
  // Authenticate checks the call's token (OK when none is required) and logs
  // a refusal: the peer and the reason, never the header.
  absl::Status Authenticate(grpc::CallbackServerContext* context, const char* method) const;

  const ServerOptions options_;
  WorkerPool* const pool_;
  MemoryBudget* const budget_;
  Metrics* const metrics_;
  std::optional<BearerAuth> auth_;  // set before the server starts
  std::atomic<std::uint64_t> next_job_{1};
  mutable std::mutex mu_;
  std::condition_variable calls_cv_;
  int calls_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace ogskel::server
