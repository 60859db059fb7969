// scheduler.h: the client's timer thread (retry backoffs). No gRPC here.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include "absl/base/thread_annotations.h"

namespace ogskel::client_internal {

using Clock = std::chrono::system_clock;

// Scheduler runs functions at given times on one thread (the client's retry
// backoffs); RunNow moves a pending one to the front (cancellation).
class Scheduler {
 public:
  Scheduler() : thread_([this] { Loop(); }) {}
  ~Scheduler() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    // A client destroyed from a callback run by this thread cannot join it.
    if (thread_.get_id() == std::this_thread::get_id()) {
      thread_.detach();
    } else {
      thread_.join();
    }
  }

  std::uint64_t At(Clock::time_point when, std::function<void()> fn) {
    std::lock_guard<std::mutex> lock(mu_);
    const std::uint64_t id = next_id_++;
    tasks_.emplace(std::make_pair(when, id), std::move(fn));
    cv_.notify_all();
    return id;
  }

  void RunNow(std::uint64_t id) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = tasks_.begin(); it != tasks_.end(); ++it) {
      if (it->first.second != id) continue;
      auto fn = std::move(it->second);
      tasks_.erase(it);
      tasks_.emplace(std::make_pair(Clock::time_point::min(), id), std::move(fn));
      cv_.notify_all();
      return;
    }
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      if (tasks_.empty()) {
        if (stop_) return;
        cv_.wait(lock);
        continue;
      }
      auto it = tasks_.begin();
      if (it->first.first > Clock::now()) {
        cv_.wait_until(lock, it->first.first);
        continue;
      }
      auto fn = std::move(it->second);
      tasks_.erase(it);
      lock.unlock();
      fn();
      lock.lock();
    }
  }

  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::pair<Clock::time_point, std::uint64_t>, std::function<void()>> tasks_
      ABSL_GUARDED_BY(mu_);
  std::uint64_t next_id_ ABSL_GUARDED_BY(mu_) = 1;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;  // last: started after the fields above exist
};

}  // namespace ogskel::client_internal
