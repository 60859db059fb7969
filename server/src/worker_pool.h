// worker_pool.h: a fixed set of worker threads with a bounded FIFO queue.
// Knows nothing of gRPC or skeletons: it runs PoolTasks.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ogskel::server {

// PoolTask is one unit of work. Exactly one of Run() (on a worker thread) or
// Drop() (never started: removed from the queue or the pool shut down) is
// called, exactly once.
class PoolTask {
 public:
  virtual ~PoolTask() = default;
  virtual void Run() = 0;
  virtual void Drop(const absl::Status& why) = 0;
};

// WorkerPool runs tasks on `workers` threads. At most `workers + queue_depth`
// tasks are admitted (running or waiting) at a time; Submit refuses more at
// once. Thread-safe.
class WorkerPool {
 public:
  WorkerPool(int workers, int queue_depth);
  ~WorkerPool();  // Shutdown()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Submit queues `task`. Returns the number of tasks queued ahead of it, or
  // ResourceExhausted when the queue is full (with a retry hint),
  // Unavailable after Shutdown().
  absl::StatusOr<std::uint32_t> Submit(std::shared_ptr<PoolTask> task);

  // Full returns ResourceExhausted (the same error Submit would give) when a
  // task submitted now would be refused; a hint only, nothing is reserved.
  absl::Status CheckCapacity() const;

  // Remove takes `task` out of the queue if it is still waiting; true when it
  // was removed (the caller then owns calling Drop()), false when it already
  // runs, ran, or was never queued.
  bool Remove(const PoolTask* task);

  // Shutdown drops the queued tasks with Unavailable, waits for the running
  // ones to return and joins the threads. Idempotent.
  void Shutdown();

  // RetryHint is how long a refused task should wait before it is offered
  // again: the mean run time of recent tasks times the tasks admitted
  // (running and queued) per worker, i.e. about when today's backlog has
  // drained, times a contention factor, clamped to [50 ms, 5 s]; 2 s while
  // no task has finished (nothing to estimate from). The factor grows with
  // each refusal and shrinks with each finished task, so that the waiting
  // clients come back about as often as workers free up (the backlog alone
  // does not count the clients waiting outside the queue).
  std::chrono::milliseconds RetryHint() const;

  int workers() const { return static_cast<int>(threads_.size()); }
  int queue_depth() const { return queue_depth_; }
  std::uint32_t queued() const;
  std::uint32_t running() const;

 private:
  void WorkerLoop();
  // AdmitLocked: OK when a task may be queued now; Unavailable while
  // stopping; ResourceExhausted when full, which also counts the refusal
  // towards RetryHint's contention factor.
  absl::Status AdmitLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const int queue_depth_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::shared_ptr<PoolTask>> queue_ ABSL_GUARDED_BY(mu_);
  std::uint32_t running_ ABSL_GUARDED_BY(mu_) = 0;
  // Moving average of the tasks' run times, seconds; < 0 until one finished.
  double mean_run_seconds_ ABSL_GUARDED_BY(mu_) = -1;
  // >= 1; see RetryHint. Mutable: refusals happen in const CheckCapacity.
  mutable double contention_ ABSL_GUARDED_BY(mu_) = 1;
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> threads_;
};

}  // namespace ogskel::server
