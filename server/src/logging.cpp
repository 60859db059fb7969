#include "logging.h"

#include <atomic>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "grpc/support/log.h"
#include "log_limiter.h"
#include "spdlog/sinks/stdout_sinks.h"
#include "spdlog/spdlog.h"

namespace ogskel::server {
namespace {

std::atomic<bool> g_json{false};

spdlog::level::level_enum ToSpd(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug: return spdlog::level::debug;
    case LogLevel::kInfo: return spdlog::level::info;
    case LogLevel::kWarn: return spdlog::level::warn;
    case LogLevel::kError: return spdlog::level::err;
  }
  return spdlog::level::info;
}

void AppendJsonString(std::string_view s, std::string* out) {
  out->push_back('"');
  for (char c : s) {
    switch (c) {
      case '"': out->append("\\\""); break;
      case '\\': out->append("\\\\"); break;
      case '\n': out->append("\\n"); break;
      case '\r': out->append("\\r"); break;
      case '\t': out->append("\\t"); break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          absl::StrAppendFormat(out, "\\u%04x", static_cast<unsigned char>(c));
        } else {
          out->push_back(c);
        }
    }
  }
  out->push_back('"');
}

// Limiter is the process-wide rate limit of LogLine::RateLimited (never
// destroyed: gRPC's threads may log while the process exits).
LogLimiter& Limiter() {
  static LogLimiter* limiter = new LogLimiter(10, std::chrono::seconds(10));
  return *limiter;
}

// GrpcLog receives gRPC's own log lines (gpr_log), which would otherwise go
// to stderr in gRPC's format and break --log-format json.
void GrpcLog(gpr_log_func_args* args) {
  LogLevel level = LogLevel::kDebug;
  if (args->severity == GPR_LOG_SEVERITY_ERROR) {
    level = LogLevel::kError;
  } else if (args->severity == GPR_LOG_SEVERITY_INFO) {
    level = LogLevel::kInfo;
  }
  std::string_view file = args->file != nullptr ? args->file : "";
  if (const std::size_t slash = file.rfind('/'); slash != std::string_view::npos) {
    file.remove_prefix(slash + 1);
  }
  const std::uint64_t line = args->line > 0 ? static_cast<std::uint64_t>(args->line) : 0;
  LogLine(level, "grpc")
      .RateLimited(absl::StrCat("grpc ", absl::string_view(file.data(), file.size()), ":", line))
      .Str("file", file)
      .Num("line", line)
      .Str("message", args->message != nullptr ? args->message : "");
}

bool NeedsQuotes(std::string_view s) {
  if (s.empty()) return true;
  for (char c : s) {
    if (c == ' ' || c == '"' || c == '=' || static_cast<unsigned char>(c) < 0x20) return true;
  }
  return false;
}

}  // namespace

absl::Status ConfigureLogger(std::string_view level, std::string_view format) {
  spdlog::level::level_enum lvl;
  if (level == "trace") lvl = spdlog::level::trace;
  else if (level == "debug") lvl = spdlog::level::debug;
  else if (level == "info") lvl = spdlog::level::info;
  else if (level == "warn") lvl = spdlog::level::warn;
  else if (level == "error") lvl = spdlog::level::err;
  else if (level == "off") lvl = spdlog::level::off;
  else
    return absl::InvalidArgumentError(absl::StrCat(
        "--log-level must be trace, debug, info, warn, error or off, not '", std::string(level),
        "'"));
  bool json;
  if (format == "text") json = false;
  else if (format == "json") json = true;
  else
    return absl::InvalidArgumentError(
        absl::StrCat("--log-format must be text or json, not '", std::string(format), "'"));

  auto logger = std::make_shared<spdlog::logger>(
      "ogskel", std::make_shared<spdlog::sinks::stderr_sink_mt>());
  logger->set_level(lvl);
  logger->flush_on(spdlog::level::info);
  if (json) {
    logger->set_pattern(R"({"ts":"%Y-%m-%dT%H:%M:%S.%fZ","level":"%l",%v})",
                        spdlog::pattern_time_type::utc);
  } else {
    logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %L %v");
  }
  g_json.store(json);
  spdlog::set_default_logger(std::move(logger));
  gpr_set_log_function(&GrpcLog);
  return absl::OkStatus();
}

void FlushSuppressedLogLines() {
  for (const auto& [kind, count] : Limiter().TakeSuppressed()) {
    LogLine(LogLevel::kWarn, "log_suppressed").Str("of", kind).Num("count", count);
  }
}

LogLine::LogLine(LogLevel level, std::string_view event)
    : level_(level), enabled_(spdlog::should_log(ToSpd(level))), json_(g_json.load()) {
  if (!enabled_) return;
  if (json_) {
    text_ = "\"event\":";
    AppendJsonString(event, &text_);
  } else {
    text_.assign(event);
  }
}

LogLine::~LogLine() {
  if (!enabled_) return;
  if (!kind_.empty()) {
    std::uint64_t suppressed = 0;
    if (!Limiter().Admit(kind_, &suppressed)) return;
    if (suppressed > 0) Num("suppressed", suppressed);
  }
  spdlog::log(ToSpd(level_), "{}", text_);
}

LogLine& LogLine::RateLimited(std::string kind) {
  if (enabled_) kind_ = std::move(kind);
  return *this;
}

void LogLine::Key(std::string_view key) {
  if (json_) {
    text_.push_back(',');
    AppendJsonString(key, &text_);
    text_.push_back(':');
  } else {
    text_.push_back(' ');
    text_.append(key);
    text_.push_back('=');
  }
}

LogLine& LogLine::Str(std::string_view key, std::string_view value) {
  if (!enabled_) return *this;
  Key(key);
  if (json_ || NeedsQuotes(value)) {
    AppendJsonString(value, &text_);
  } else {
    text_.append(value);
  }
  return *this;
}

LogLine& LogLine::Num(std::string_view key, std::uint64_t value) {
  if (!enabled_) return *this;
  Key(key);
  absl::StrAppend(&text_, value);
  return *this;
}

LogLine& LogLine::Num(std::string_view key, double value) {
  if (!enabled_) return *this;
  Key(key);
  absl::StrAppendFormat(&text_, "%.6g", value);
  return *this;
}

LogLine& LogLine::Bool(std::string_view key, bool value) {
  if (!enabled_) return *this;
  Key(key);
  text_.append(value ? "true" : "false");
  return *this;
}

}  // namespace ogskel::server
