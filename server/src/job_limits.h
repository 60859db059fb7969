// job_limits.h: what bounds a job's upload: the memory budget all jobs share
// (bytes of buffered points, --memory-budget-bytes), the part of it one job
// holds, and the per-job limits. No gRPC here. (Not "limits.h": that name is
// the C library's, and this folder is on the include path.)
#pragma once

#include <atomic>
#include <cstdint>

namespace ogskel::server {

// MemoryBudget counts bytes held by all jobs against a fixed limit.
// Thread-safe (lock-free).
class MemoryBudget {
 public:
  explicit MemoryBudget(std::uint64_t limit) : limit_(limit) {}
  // TryReserve adds `bytes` when they fit; false (and nothing reserved) if not.
  bool TryReserve(std::uint64_t bytes);
  void Release(std::uint64_t bytes);
  std::uint64_t used() const { return used_.load(std::memory_order_relaxed); }
  std::uint64_t limit() const { return limit_; }

 private:
  const std::uint64_t limit_;
  std::atomic<std::uint64_t> used_{0};
};

// Reservation is the part of a MemoryBudget one job holds; released on
// destruction or Reset().
class Reservation {
 public:
  explicit Reservation(MemoryBudget* budget) : budget_(budget) {}
  ~Reservation() { Reset(); }
  Reservation(const Reservation&) = delete;
  Reservation& operator=(const Reservation&) = delete;

  // Grow makes the reservation at least `total` bytes; false if the budget
  // cannot give the difference (the reservation is then unchanged).
  bool Grow(std::uint64_t total);
  void Reset();
  std::uint64_t bytes() const { return bytes_; }

 private:
  MemoryBudget* budget_;
  std::uint64_t bytes_ = 0;
};

// JobLimits are the per-job limits and the shared memory budget.
struct JobLimits {
  std::uint64_t max_points = 0;
  MemoryBudget* budget = nullptr;
};

}  // namespace ogskel::server
