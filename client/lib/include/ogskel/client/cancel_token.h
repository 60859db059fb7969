// ogskel/client/cancel_token.h: CancelToken, which cancels ogskel::Client
// calls from any thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

#include "absl/base/thread_annotations.h"

namespace ogskel {

// CancelToken cancels calls from any thread: Cancel() cancels the calls
// using it now (ClientContext::TryCancel; they finish with CANCELLED) and
// every later call made with it at once. The token must outlive the calls
// that use it. Thread-safe.
class CancelToken {
 public:
  CancelToken() = default;
  CancelToken(const CancelToken&) = delete;
  CancelToken& operator=(const CancelToken&) = delete;

  void Cancel();
  bool cancelled() const { return cancelled_.load(std::memory_order_acquire); }

  // For the client's calls: Register runs `on_cancel` when the token is (or
  // already was) cancelled; the returned id is passed to Unregister, after
  // which `on_cancel` is no longer called (Unregister waits if it is running).
  std::uint64_t Register(std::function<void()> on_cancel);
  void Unregister(std::uint64_t id);

 private:
  struct Entry {
    std::uint64_t id;
    std::function<void()> fn;
  };
  std::atomic<bool> cancelled_{false};
  std::mutex mu_;
  std::uint64_t next_id_ ABSL_GUARDED_BY(mu_) = 1;
  std::vector<Entry> callbacks_ ABSL_GUARDED_BY(mu_);
};

}  // namespace ogskel
