// client_impl.h: Client::Impl, what every call of one Client shares: the
// channel and its stubs, the token, the retry timer and the count of calls
// and attempts in flight (the client waits for them when destroyed).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "ogskel/client/client.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "scheduler.h"

namespace ogskel {

class Client::Impl {
 public:
  Impl(std::string target, ClientOptions options, std::shared_ptr<grpc::Channel> channel,
       std::string authorization)
      : target_(std::move(target)),
        options_(std::move(options)),
        authorization_(std::move(authorization)),
        channel_(std::move(channel)),
        stub_(v1::Skeletonizer::NewStub(channel_)),
        health_(grpc::health::v1::Health::NewStub(channel_)),
        rng_(std::random_device{}()) {}

  ~Impl() {
    // Calls reference the stub and the scheduler, attempts hold channel
    // references (in their ClientContext): wait for both, so that the
    // channel's last reference goes here, never on a gRPC thread.
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return active_ == 0; });
  }

  // CallStarted / CallEnded bracket each call and each attempt.
  void CallStarted() {
    std::lock_guard<std::mutex> lock(mu_);
    ++active_;
  }
  void CallEnded() {
    std::lock_guard<std::mutex> lock(mu_);
    if (--active_ == 0) cv_.notify_all();
  }

  // Backoff is the delay before retry `attempt` + 1 after attempt `attempt`
  // failed under `policy`; `pushback` (>= 0) is the server's hint.
  std::chrono::milliseconds Backoff(const RetryPolicy& policy, int attempt, long long pushback) {
    if (pushback >= 0) {
      return std::min(std::chrono::milliseconds(pushback), policy.max_pushback);
    }
    // pow() of a large attempt count is inf, and min() brings it back.
    double ms = static_cast<double>(policy.initial_backoff.count()) *
                std::pow(policy.backoff_multiplier, attempt - 1);
    ms = std::min(ms, static_cast<double>(policy.max_backoff.count()));
    double factor;
    {
      std::lock_guard<std::mutex> lock(rng_mu_);
      std::uniform_real_distribution<double> jitter(1 - policy.jitter, 1 + policy.jitter);
      factor = jitter(rng_);
    }
    return std::chrono::milliseconds(static_cast<long long>(std::max(0.0, ms * factor)));
  }

  // Prepare sets what every attempt's context carries: the deadline and the
  // token.
  void Prepare(client_internal::Clock::time_point deadline, grpc::ClientContext* ctx) const {
    ctx->set_deadline(deadline);
    if (!authorization_.empty()) ctx->AddMetadata("authorization", authorization_);
  }

  const std::string target_;
  const ClientOptions options_;
  const std::string authorization_;  // "Bearer <token>", or empty
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Skeletonizer::Stub> stub_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
  client_internal::Scheduler scheduler_;

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  int active_ ABSL_GUARDED_BY(mu_) = 0;
  std::mutex rng_mu_;
  std::mt19937_64 rng_ ABSL_GUARDED_BY(rng_mu_);
};

namespace client_internal {

// DeadlineOf is the call's deadline: CallOptions::deadline when set, else
// now + timeout.
inline Clock::time_point DeadlineOf(const CallOptions& call) {
  if (call.deadline != Clock::time_point::max()) return call.deadline;
  return Clock::now() + call.timeout;
}

}  // namespace client_internal
}  // namespace ogskel
