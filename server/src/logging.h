// logging.h: the server's structured log lines (spdlog underneath, text or
// JSON). spdlog stays out of this header.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace ogskel::server {

enum class LogLevel { kDebug, kInfo, kWarn, kError };

// ConfigureLogging sets the process-wide logger: `level` one of trace, debug,
// info, warn, error, off; `format` "text" (human-readable) or "json" (one
// object per line: ts, level, event and the fields). InvalidArgument
// otherwise. gRPC's own log lines go through it too (event "grpc": file,
// line, message), at the levels GRPC_VERBOSITY lets through (ERROR by
// default), rate-limited per line of gRPC's code.
absl::Status ConfigureLogger(std::string_view level, std::string_view format);

// FlushSuppressedLogLines writes, for each kind of rate-limited line (see
// LogLine::RateLimited) that had lines held back since its last one, a line
// `log_suppressed` {of: the kind, count}. Called when the server stops.
void FlushSuppressedLogLines();

// LogLine builds one log event of named fields and writes it on destruction:
//   LogLine(LogLevel::kInfo, "job").Str("id", id).Num("points", n);
class LogLine {
 public:
  LogLine(LogLevel level, std::string_view event);
  ~LogLine();
  LogLine(const LogLine&) = delete;
  LogLine& operator=(const LogLine&) = delete;

  // RateLimited makes the line one of the kind `kind`: at most 10 lines of
  // a kind are written per 10 s; the others are counted, and the next line
  // written carries the count as `suppressed`.
  LogLine& RateLimited(std::string kind);

  LogLine& Str(std::string_view key, std::string_view value);
  LogLine& Num(std::string_view key, std::uint64_t value);
  LogLine& Num(std::string_view key, double value);
  LogLine& Bool(std::string_view key, bool value);

 private:
  void Key(std::string_view key);
  LogLevel level_;
  bool enabled_;
  bool json_;
  std::string text_;
  std::string kind_;  // RateLimited's, or empty
};

}  // namespace ogskel::server
