#include "upload_watchdog.h"

#include <algorithm>
#include <utility>

namespace ogskel::server {

UploadWatchdog::UploadWatchdog(std::chrono::milliseconds timeout) : timeout_(timeout) {
  std::lock_guard<std::mutex> lock(mu_);
  running_ = entries_.end();
  if (timeout_.count() > 0) thread_ = std::thread([this] { Loop(); });
}

UploadWatchdog::~UploadWatchdog() { Stop(); }

void UploadWatchdog::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::unique_ptr<UploadWatchdog::Watch> UploadWatchdog::Start(std::function<void()> on_idle) {
  if (timeout_.count() == 0) return std::unique_ptr<Watch>(new Watch(nullptr, {}));
  std::lock_guard<std::mutex> lock(mu_);
  entries_.emplace_back();
  auto it = std::prev(entries_.end());
  it->on_idle = std::move(on_idle);
  it->last_progress.store(Clock::now().time_since_epoch().count(), std::memory_order_relaxed);
  return std::unique_ptr<Watch>(new Watch(this, it));
}

void UploadWatchdog::Watch::Progress() {
  if (watchdog_ == nullptr || ended_.load(std::memory_order_relaxed)) return;
  it_->last_progress.store(Clock::now().time_since_epoch().count(), std::memory_order_relaxed);
}

void UploadWatchdog::Watch::End() {
  if (watchdog_ == nullptr || ended_.exchange(true)) return;
  watchdog_->Remove(it_);
}

void UploadWatchdog::Remove(std::list<Entry>::iterator it) {
  std::unique_lock<std::mutex> lock(mu_);
  // Wait while its on_idle runs on the watchdog's thread; from on_idle itself
  // (its reaction ending the call inline) there is nothing to wait for.
  cv_.wait(lock, [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return running_ != it || running_thread_ == std::this_thread::get_id();
  });
  if (running_ == it) running_ = entries_.end();
  entries_.erase(it);
}

void UploadWatchdog::Loop() {
  // Checks a few times per timeout: an upload is ended at most an eighth of
  // the timeout late, and the scan runs at most 8 times per timeout however
  // many uploads there are.
  const auto tick = std::clamp<std::chrono::milliseconds>(
      timeout_ / 8, std::chrono::milliseconds(5), std::chrono::milliseconds(1000));
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    cv_.wait_for(lock, tick, [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return stop_; });
    bool rescan = true;
    while (rescan && !stop_) {
      rescan = false;
      const Clock::rep idle_since = (Clock::now() - timeout_).time_since_epoch().count();
      for (auto it = entries_.begin(); it != entries_.end(); ++it) {
        if (it->fired || it->last_progress.load(std::memory_order_relaxed) > idle_since) continue;
        it->fired = true;
        running_ = it;
        running_thread_ = std::this_thread::get_id();
        const std::function<void()> on_idle = it->on_idle;
        lock.unlock();
        on_idle();
        lock.lock();
        // Remove() from on_idle itself erased the entry (and reset running_):
        // `it` is gone, scan again (what fired is skipped).
        const bool erased = running_ != it;
        running_ = entries_.end();
        running_thread_ = {};
        cv_.notify_all();
        if (erased) {
          rescan = true;
          break;
        }
      }
    }
  }
}

}  // namespace ogskel::server
