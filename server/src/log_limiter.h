// log_limiter.h: the rate limit of repeated log lines (a flood of refused
// calls, or of gRPC's own complaints, must not flood the log). No spdlog
// here: LogLine (logging.h) asks it.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"

namespace ogskel::server {

// LogLimiter lets at most `burst` lines of each kind (a key such as
// "auth missing bearer token") through per `window`, and counts the others:
// the next line of that kind let through carries the count, and
// TakeSuppressed() returns what is still held back (when the log ends). A
// kind that has been quiet for a window, with nothing held back, is
// forgotten, so the kinds do not pile up. Thread-safe.
class LogLimiter {
 public:
  using Clock = std::chrono::steady_clock;

  LogLimiter(int burst, Clock::duration window,
             std::function<Clock::time_point()> now = &Clock::now);

  // Admit: true when a line of `key` may be written now; *suppressed is then
  // the number of its lines held back since the last one written (0 when
  // refused).
  bool Admit(std::string_view key, std::uint64_t* suppressed);

  // TakeSuppressed returns the counts still held back, by key, and forgets
  // them.
  std::vector<std::pair<std::string, std::uint64_t>> TakeSuppressed();

  // kinds is the number of kinds remembered (for tests).
  std::size_t kinds() const;

 private:
  struct Kind {
    Clock::time_point window_start;
    int admitted = 0;  // in the current window
    std::uint64_t suppressed = 0;
  };
  void ForgetQuietLocked(Clock::time_point now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const int burst_;
  const Clock::duration window_;
  const std::function<Clock::time_point()> now_;
  mutable std::mutex mu_;
  std::map<std::string, Kind, std::less<>> kinds_ ABSL_GUARDED_BY(mu_);
  Clock::time_point last_forget_ ABSL_GUARDED_BY(mu_);
};

}  // namespace ogskel::server
