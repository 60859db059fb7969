#include "worker_pool.h"

#include <algorithm>

#include "absl/strings/str_format.h"

namespace ogskel::server {

namespace {
// RetryHint's contention factor: x1.1 per refusal, /1.1 per finished task
// (balanced when refusals and completions match), at most the 5 s clamp's
// worth.
constexpr double kContentionStep = 1.1;
constexpr double kMaxContention = 100;
}  // namespace

WorkerPool::WorkerPool(int workers, int queue_depth) : queue_depth_(std::max(0, queue_depth)) {
  const int n = std::max(1, workers);
  threads_.reserve(n);
  for (int i = 0; i < n; ++i) threads_.emplace_back([this] { WorkerLoop(); });
}

WorkerPool::~WorkerPool() { Shutdown(); }

absl::Status WorkerPool::AdmitLocked() const {
  if (stopping_) return absl::UnavailableError("server is shutting down");
  if (running_ + queue_.size() < threads_.size() + queue_depth_) return absl::OkStatus();
  // Every refusal counts towards RetryHint's contention factor.
  contention_ = std::min(kMaxContention, contention_ * kContentionStep);
  return absl::ResourceExhaustedError(absl::StrFormat(
      "server busy: %d jobs running and %d queued, the queue is full (--workers=%d, "
      "--queue-depth=%d); retry in a few seconds, with backoff",
      running_, queue_.size(), threads_.size(), queue_depth_));
}

absl::Status WorkerPool::CheckCapacity() const {
  std::lock_guard<std::mutex> lock(mu_);
  return AdmitLocked();
}

absl::StatusOr<std::uint32_t> WorkerPool::Submit(std::shared_ptr<PoolTask> task) {
  std::uint32_t ahead;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (absl::Status s = AdmitLocked(); !s.ok()) return s;
    ahead = static_cast<std::uint32_t>(queue_.size());
    queue_.push_back(std::move(task));
  }
  cv_.notify_one();
  return ahead;
}

bool WorkerPool::Remove(const PoolTask* task) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = std::find_if(queue_.begin(), queue_.end(),
                         [task](const std::shared_ptr<PoolTask>& t) { return t.get() == task; });
  if (it == queue_.end()) return false;
  queue_.erase(it);
  return true;
}

void WorkerPool::Shutdown() {
  std::deque<std::shared_ptr<PoolTask>> dropped;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    dropped.swap(queue_);
  }
  cv_.notify_all();
  for (auto& t : dropped) t->Drop(absl::UnavailableError("server is shutting down"));
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

std::uint32_t WorkerPool::queued() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<std::uint32_t>(queue_.size());
}

std::uint32_t WorkerPool::running() const {
  std::lock_guard<std::mutex> lock(mu_);
  return running_;
}

void WorkerPool::WorkerLoop() {
  for (;;) {
    std::shared_ptr<PoolTask> task;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
        return stopping_ || !queue_.empty();
      });
      if (queue_.empty()) return;  // stopping
      task = std::move(queue_.front());
      queue_.pop_front();
      ++running_;
    }
    const auto start = std::chrono::steady_clock::now();
    task->Run();
    task.reset();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::lock_guard<std::mutex> lock(mu_);
    --running_;
    // An exponential moving average: follows a change of load within a few
    // tasks, and one odd task moves it by a fifth.
    mean_run_seconds_ =
        mean_run_seconds_ < 0 ? seconds : mean_run_seconds_ + 0.2 * (seconds - mean_run_seconds_);
    contention_ = std::max(1.0, contention_ / kContentionStep);
  }
}

std::chrono::milliseconds WorkerPool::RetryHint() const {
  constexpr double kMinMs = 50, kMaxMs = 5000, kNoEstimateMs = 2000;
  std::lock_guard<std::mutex> lock(mu_);
  if (mean_run_seconds_ < 0) return std::chrono::milliseconds(static_cast<int>(kNoEstimateMs));
  const double admitted = static_cast<double>(running_ + queue_.size());
  const double ms = 1000 * mean_run_seconds_ * std::max(1.0, admitted) * contention_ /
                    static_cast<double>(threads_.size());
  return std::chrono::milliseconds(static_cast<long long>(std::clamp(ms, kMinMs, kMaxMs)));
}

}  // namespace ogskel::server
