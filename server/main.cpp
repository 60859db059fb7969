// ogskel-server: the ogskel gRPC service. Parses flags (each also settable as
// an OGSKEL_<FLAG> environment variable; the command line wins), starts the
// server and drains it on SIGTERM/SIGINT.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pthread.h>
#include <sys/resource.h>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_replace.h"
#include "ogskel/server/server.h"

// Each flag's default is the ServerOptions (or LogOptions) default, written
// once in ogskel/server/options.h.
namespace {
using ogskel::server::LogOptions;
using ogskel::server::ServerOptions;
double Seconds(std::chrono::milliseconds d) { return static_cast<double>(d.count()) / 1000.0; }
}  // namespace

ABSL_FLAG(std::string, address, ServerOptions{}.address,
          "host:port to listen on (port 0: any free port)");
ABSL_FLAG(int32_t, workers, ServerOptions{}.workers,
          "worker threads computing skeletons; 0 = hardware cores");
ABSL_FLAG(int32_t, queue_depth, ServerOptions{}.queue_depth,
          "jobs that may wait for a worker; more get RESOURCE_EXHAUSTED at once");
ABSL_FLAG(uint64_t, max_points, ServerOptions{}.max_points, "most points one job may upload");
ABSL_FLAG(uint64_t, max_message_bytes, ServerOptions{}.max_message_bytes,
          "largest request message accepted, in bytes");
ABSL_FLAG(uint64_t, memory_budget_bytes, ServerOptions{}.memory_budget_bytes,
          "bytes of buffered points (12 per point) all jobs together may hold");
ABSL_FLAG(double, upload_idle_timeout, Seconds(ServerOptions{}.upload_idle_timeout),
          "seconds an upload may go without a message adding options or points before it is "
          "ended (DEADLINE_EXCEEDED) and its memory freed; 0 = never");
ABSL_FLAG(int32_t, max_uploads_per_peer, ServerOptions{}.max_uploads_per_peer,
          "uploads one client IP address may have in progress at once; more get "
          "RESOURCE_EXHAUSTED at once; 0 = no limit");
ABSL_FLAG(double, connection_idle_timeout, Seconds(ServerOptions{}.connection_idle_timeout),
          "seconds a connection may stay without calls (or unfinished handshake) before it is "
          "closed; 0 = never");
ABSL_FLAG(double, max_connection_age, Seconds(ServerOptions{}.max_connection_age),
          "seconds after which a connection is closed (GOAWAY) so clients re-resolve and reach "
          "new replicas; 0 = never");
ABSL_FLAG(double, max_connection_age_grace, Seconds(ServerOptions{}.max_connection_age_grace),
          "seconds calls on a connection past --max-connection-age get to finish");
ABSL_FLAG(double, drain_seconds, Seconds(ServerOptions{}.drain),
          "on SIGTERM/SIGINT: time running and queued jobs get to finish before they are "
          "cancelled");
ABSL_FLAG(std::string, metrics_address, ServerOptions{}.metrics_address,
          "host:port of the Prometheus /metrics endpoint (e.g. 0.0.0.0:9090); empty = off");
ABSL_FLAG(bool, reflection, ServerOptions{}.reflection,
          "serve gRPC server reflection (grpcurl); with --auth-token-file it needs the token");
ABSL_FLAG(std::string, tls_cert, ServerOptions{}.tls_cert_file,
          "PEM certificate chain of the server; with --tls-key enables TLS");
ABSL_FLAG(std::string, tls_key, ServerOptions{}.tls_key_file,
          "PEM private key of the server, unencrypted (with --tls-cert)");
ABSL_FLAG(std::string, tls_client_ca, ServerOptions{}.tls_client_ca_file,
          "PEM CA bundle; when set, clients must present a certificate it signed (mutual TLS)");
ABSL_FLAG(std::string, auth_token_file, ServerOptions{}.auth_token_file,
          "file holding the bearer token clients must send (authorization: Bearer ...); "
          "empty = no token; health checks stay open");
ABSL_FLAG(std::string, log_level, LogOptions{}.level, "trace, debug, info, warn, error or off");
ABSL_FLAG(std::string, log_format, LogOptions{}.format, "text or json (one object per line)");

namespace {

constexpr const char* kFlagNames[] = {
    "address",
    "workers",
    "queue_depth",
    "max_points",
    "max_message_bytes",
    "memory_budget_bytes",
    "upload_idle_timeout",
    "max_uploads_per_peer",
    "connection_idle_timeout",
    "max_connection_age",
    "max_connection_age_grace",
    "drain_seconds",
    "metrics_address",
    "reflection",
    "tls_cert",
    "tls_key",
    "tls_client_ca",
    "auth_token_file",
    "log_level",
    "log_format",
};

// ApplyEnvironment sets each flag from OGSKEL_<NAME> when that is set; called
// before the command line is parsed, so the command line wins.
bool ApplyEnvironment() {
  bool ok = true;
  for (const char* name : kFlagNames) {
    const std::string var = "OGSKEL_" + absl::AsciiStrToUpper(name);
    const char* value = std::getenv(var.c_str());
    if (value == nullptr) continue;
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    std::string error;
    if (flag == nullptr || !flag->ParseFrom(value, &error)) {
      std::fprintf(stderr, "ogskel-server: bad %s='%s': %s\n", var.c_str(), value, error.c_str());
      ok = false;
    }
  }
  return ok;
}

// MillisecondsFlag converts a flag of seconds; false (with a message) for a
// negative, NaN or absurdly large value. The range of each duration is
// checked by ValidateServerOptions.
bool MillisecondsFlag(const char* flag, double seconds, std::chrono::milliseconds* out) {
  if (!(seconds >= 0 && seconds <= 1e9)) {
    std::fprintf(stderr, "ogskel-server: %s=%g must be a number of seconds >= 0\n", flag, seconds);
    return false;
  }
  *out = std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(seconds * 1000)));
  return true;
}

// RaiseOpenFileLimit lifts the soft limit on open files to the hard one.
// Every connection is a file descriptor, and gRPC 1.51 stops accepting
// connections for good once accept() fails for want of one (EMFILE): a soft
// limit of 1024, common outside containers, would let a thousand idle
// connections take the server off the network.
void RaiseOpenFileLimit() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur >= limit.rlim_max) return;
  rlimit raised = limit;
  raised.rlim_cur = limit.rlim_max;
  // An unlimited hard limit is still capped by the kernel (fs.nr_open).
  if (setrlimit(RLIMIT_NOFILE, &raised) != 0 && limit.rlim_max == RLIM_INFINITY) {
    raised.rlim_cur = 1 << 20;
    setrlimit(RLIMIT_NOFILE, &raised);
  }
}

// DashesToUnderscores rewrites --queue-depth=3 as --queue_depth=3 (Abseil
// flag names cannot hold dashes); values are left alone.
std::vector<std::string> DashesToUnderscores(int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  for (std::size_t i = 1; i < args.size(); ++i) {
    std::string& a = args[i];
    if (a == "--") break;
    if (a.size() < 3 || a[0] != '-' || a[1] != '-') continue;
    const std::size_t end = std::min(a.find('='), a.size());
    for (std::size_t j = 2; j < end; ++j) {
      if (a[j] == '-') a[j] = '_';
    }
  }
  return args;
}

}  // namespace

int main(int argc, char** argv) {
  absl::FlagsUsageConfig config;
  // Flags are listed under the program's name, not the path of the source
  // file they were compiled from (which --help used to print).
  config.normalize_filename = [](absl::string_view file) {
    return std::string(absl::StrContains(file, "server/main.cpp") ? "ogskel-server" : file);
  };
  config.contains_help_flags = [](absl::string_view file) { return file == "ogskel-server"; };
  config.contains_helpshort_flags = config.contains_help_flags;
  config.version_string = [] { return std::string("ogskel-server ") + ogskel::server::Version() + "\n"; };
  absl::SetFlagsUsageConfig(config);
  absl::SetProgramUsageMessage(
      "ogskel-server [--flag=value ...]\n\n"
      "The ogskel gRPC service (ogskel.v1.Skeletonizer): curve skeletons of point clouds.\n"
      "Every flag can also be set as an environment variable OGSKEL_<FLAG> (e.g.\n"
      "OGSKEL_WORKERS=4); a flag on the command line wins. SIGTERM/SIGINT drain the\n"
      "server (health NOT_SERVING, no new calls, jobs get --drain-seconds) and exit 0.\n"
      "Flag names may be written with - or _ (--queue-depth or --queue_depth).");
  if (!ApplyEnvironment()) return 2;
  std::vector<std::string> args = DashesToUnderscores(argc, argv);
  std::vector<char*> arg_ptrs;
  for (std::string& a : args) arg_ptrs.push_back(a.data());
  absl::ParseCommandLine(static_cast<int>(arg_ptrs.size()), arg_ptrs.data());

  LogOptions log;
  log.level = absl::GetFlag(FLAGS_log_level);
  log.format = absl::GetFlag(FLAGS_log_format);
  if (absl::Status s = ogskel::server::ConfigureLogging(log); !s.ok()) {
    std::fprintf(stderr, "ogskel-server: %s\n", std::string(s.message()).c_str());
    return 2;
  }

  ServerOptions options;
  options.address = absl::GetFlag(FLAGS_address);
  options.workers = absl::GetFlag(FLAGS_workers);
  options.queue_depth = absl::GetFlag(FLAGS_queue_depth);
  options.max_points = absl::GetFlag(FLAGS_max_points);
  options.max_message_bytes = absl::GetFlag(FLAGS_max_message_bytes);
  options.memory_budget_bytes = absl::GetFlag(FLAGS_memory_budget_bytes);
  options.max_uploads_per_peer = absl::GetFlag(FLAGS_max_uploads_per_peer);
  if (!MillisecondsFlag("--upload-idle-timeout", absl::GetFlag(FLAGS_upload_idle_timeout),
                        &options.upload_idle_timeout) ||
      !MillisecondsFlag("--connection-idle-timeout", absl::GetFlag(FLAGS_connection_idle_timeout),
                        &options.connection_idle_timeout) ||
      !MillisecondsFlag("--max-connection-age", absl::GetFlag(FLAGS_max_connection_age),
                        &options.max_connection_age) ||
      !MillisecondsFlag("--max-connection-age-grace",
                        absl::GetFlag(FLAGS_max_connection_age_grace),
                        &options.max_connection_age_grace) ||
      !MillisecondsFlag("--drain-seconds", absl::GetFlag(FLAGS_drain_seconds), &options.drain)) {
    return 2;
  }
  options.metrics_address = absl::GetFlag(FLAGS_metrics_address);
  options.reflection = absl::GetFlag(FLAGS_reflection);
  options.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  options.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  options.tls_client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  options.auth_token_file = absl::GetFlag(FLAGS_auth_token_file);

  RaiseOpenFileLimit();

  // Block the shutdown signals in every thread (gRPC's and the workers
  // inherit the mask) and wait for them here.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  absl::StatusOr<std::unique_ptr<ogskel::server::Server>> server =
      ogskel::server::Server::Start(options);
  if (!server.ok()) {
    std::fprintf(stderr, "ogskel-server: %s\n", std::string(server.status().message()).c_str());
    return 1;
  }
  int sig = 0;
  sigwait(&signals, &sig);
  (*server)->Shutdown();
  return 0;
}
