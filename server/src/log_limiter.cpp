#include "log_limiter.h"

namespace ogskel::server {

LogLimiter::LogLimiter(int burst, Clock::duration window,
                       std::function<Clock::time_point()> now)
    : burst_(burst), window_(window), now_(std::move(now)), last_forget_(now_()) {}

bool LogLimiter::Admit(std::string_view key, std::uint64_t* suppressed) {
  const Clock::time_point now = now_();
  std::lock_guard<std::mutex> lock(mu_);
  if (now - last_forget_ >= window_) ForgetQuietLocked(now);
  auto it = kinds_.find(key);
  if (it == kinds_.end()) it = kinds_.emplace(std::string(key), Kind{now, 0, 0}).first;
  Kind& kind = it->second;
  if (now - kind.window_start >= window_) {
    kind.window_start = now;
    kind.admitted = 0;
  }
  if (kind.admitted >= burst_) {
    ++kind.suppressed;
    *suppressed = 0;
    return false;
  }
  ++kind.admitted;
  *suppressed = kind.suppressed;
  kind.suppressed = 0;
  return true;
}

void LogLimiter::ForgetQuietLocked(Clock::time_point now) {
  last_forget_ = now;
  for (auto it = kinds_.begin(); it != kinds_.end();) {
    if (it->second.suppressed == 0 && now - it->second.window_start >= window_) {
      it = kinds_.erase(it);
    } else {
      ++it;
    }
  }
}

std::vector<std::pair<std::string, std::uint64_t>> LogLimiter::TakeSuppressed() {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [key, kind] : kinds_) {
    if (kind.suppressed > 0) out.emplace_back(key, kind.suppressed);
    kind.suppressed = 0;
  }
  return out;
}

std::size_t LogLimiter::kinds() const {
  std::lock_guard<std::mutex> lock(mu_);
  return kinds_.size();
}

}  // namespace ogskel::server
