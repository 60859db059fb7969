#include "job_limits.h"

namespace ogskel::server {

bool MemoryBudget::TryReserve(std::uint64_t bytes) {
  std::uint64_t used = used_.load(std::memory_order_relaxed);
  do {
    if (bytes > limit_ || used > limit_ - bytes) return false;
  } while (!used_.compare_exchange_weak(used, used + bytes, std::memory_order_relaxed));
  return true;
}

void MemoryBudget::Release(std::uint64_t bytes) {
  used_.fetch_sub(bytes, std::memory_order_relaxed);
}

bool Reservation::Grow(std::uint64_t total) {
  if (total <= bytes_) return true;
  if (!budget_->TryReserve(total - bytes_)) return false;
  bytes_ = total;
  return true;
}

void Reservation::Reset() {
  if (bytes_ > 0) budget_->Release(bytes_);
  bytes_ = 0;
}

}  // namespace ogskel::server
