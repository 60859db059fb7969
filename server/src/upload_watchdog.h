// upload_watchdog.h: ends uploads that make no progress
// (--upload-idle-timeout). An upload that stops sending still holds its
// memory reservation and its call; gRPC has no read timeout of its own, and
// the call's deadline is the client's to choose. No gRPC here.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <thread>

#include "absl/base/thread_annotations.h"

namespace ogskel::server {

// UploadWatchdog runs one thread that checks the watched uploads a few times
// per timeout and, for each one that has not shown progress for `timeout`,
// calls its on_idle once. An upload is ended at most timeout + timeout/8
// after its last progress. Thread-safe.
class UploadWatchdog {
 public:
  using Clock = std::chrono::steady_clock;

  // timeout 0 = never: Watch() returns a watch that never fires, no thread.
  explicit UploadWatchdog(std::chrono::milliseconds timeout);
  ~UploadWatchdog();  // Stop()
  UploadWatchdog(const UploadWatchdog&) = delete;
  UploadWatchdog& operator=(const UploadWatchdog&) = delete;

  class Watch;

  // Start watches one upload from now on; `on_idle` runs on the watchdog's
  // thread. Destroying (or End()ing) the Watch stops it.
  std::unique_ptr<Watch> Start(std::function<void()> on_idle);

  // Stop ends the thread; no on_idle runs once it returns. Idempotent.
  void Stop();

  std::chrono::milliseconds timeout() const { return timeout_; }

 private:
  struct Entry {
    std::function<void()> on_idle;
    std::atomic<Clock::rep> last_progress;
    bool fired = false;  // mu_
  };

  void Loop();
  void Remove(std::list<Entry>::iterator it);

  const std::chrono::milliseconds timeout_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::list<Entry> entries_ ABSL_GUARDED_BY(mu_);
  // The entry whose on_idle runs now (entries_.end(): none), and its thread.
  std::list<Entry>::iterator running_ ABSL_GUARDED_BY(mu_);
  std::thread::id running_thread_ ABSL_GUARDED_BY(mu_);
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;  // last: started once the rest exists
};

// Watch is one watched upload.
class UploadWatchdog::Watch {
 public:
  ~Watch() { End(); }
  Watch(const Watch&) = delete;
  Watch& operator=(const Watch&) = delete;

  // Progress records that the upload moved (lock-free).
  void Progress();
  // End stops watching; once it returns on_idle is not running (unless End
  // is called from on_idle itself) and never will. Idempotent.
  void End();

 private:
  friend class UploadWatchdog;
  Watch(UploadWatchdog* watchdog, std::list<Entry>::iterator it) : watchdog_(watchdog), it_(it) {}
  UploadWatchdog* const watchdog_;  // null: a watch that never fires
  std::list<Entry>::iterator it_;
  std::atomic<bool> ended_{false};
};

}  // namespace ogskel::server
