#include "ogskel/server/server.h"

#include <sys/resource.h>

#include <algorithm>
#include <climits>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "auth.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "logging.h"
#include "metrics.h"
#include "job_limits.h"
#include "listen_address.h"
#include "reflection.h"
#include "service.h"
#include "worker_pool.h"

#ifndef OGSKEL_VERSION
#define OGSKEL_VERSION "unknown"
#endif

namespace ogskel::server {

const char* Version() { return OGSKEL_VERSION; }

absl::Status ConfigureLogging(const std::string& level, const std::string& format) {
  return ConfigureLogger(level, format);
}

absl::Status ConfigureLogging(const LogOptions& options) {
  return ConfigureLogger(options.level, options.format);
}

absl::Status ValidateServerOptions(const ServerOptions& o) {
  if (absl::Status s = ValidateListenAddress("--address", o.address); !s.ok()) return s;
  if (!o.metrics_address.empty()) {
    if (absl::Status s = ValidateListenAddress("--metrics-address", o.metrics_address); !s.ok()) {
      return s;
    }
  }
  if (o.workers < 0 || o.workers > 1024) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--workers=%d must be 0 (hardware cores) .. 1024", o.workers));
  }
  if (o.queue_depth < 0 || o.queue_depth > 1'000'000) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--queue-depth=%d must be 0 .. 1000000", o.queue_depth));
  }
  if (o.max_points == 0 || o.max_points > (1ull << 31)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--max-points=%d must be 1 .. 2^31", o.max_points));
  }
  if (o.max_message_bytes < 1024 || o.max_message_bytes > static_cast<std::uint64_t>(INT_MAX)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max-message-bytes=%d must be 1024 .. %d", o.max_message_bytes, INT_MAX));
  }
  const std::pair<const char*, std::chrono::milliseconds> durations[] = {
      {"--upload-idle-timeout", o.upload_idle_timeout},
      {"--connection-idle-timeout", o.connection_idle_timeout},
      {"--max-connection-age", o.max_connection_age},
      {"--max-connection-age-grace", o.max_connection_age_grace},
      {"--drain-seconds", o.drain},
  };
  for (const auto& [flag, d] : durations) {
    // A day at most: gRPC takes its durations as int milliseconds.
    if (d.count() < 0 || d > std::chrono::hours(24)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s=%g must be 0 .. 86400 seconds", flag, static_cast<double>(d.count()) / 1000));
    }
  }
  if (o.max_uploads_per_peer < 0 || o.max_uploads_per_peer > 1'000'000) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max-uploads-per-peer=%d must be 0 (no limit) .. 1000000", o.max_uploads_per_peer));
  }
  if (o.memory_budget_bytes < 12) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--memory-budget-bytes=%d must hold at least one point (12 bytes)",
        o.memory_budget_bytes));
  }
  if (o.tls_cert_file.empty() != o.tls_key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key must be given together");
  }
  if (!o.tls_client_ca_file.empty() && o.tls_cert_file.empty()) {
    return absl::InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
  }
  return absl::OkStatus();
}

class Server::Impl {
 public:
  explicit Impl(const ServerOptions& options)
      : options_(options),
        pool_(options.workers > 0 ? options.workers
                                  : std::max(1u, std::thread::hardware_concurrency()),
              options.queue_depth),
        budget_(options.memory_budget_bytes),
        service_(options, &pool_, &budget_, &metrics_),
        reflection_({"ogskel.v1.Skeletonizer", "grpc.health.v1.Health",
                     "grpc.reflection.v1alpha.ServerReflection"},
                    [this](grpc::CallbackServerContext* context, const char* method) {
                      return service_.Authenticate(context, method);
                    }) {}

  // The endpoint's sampler reads pool_, budget_ and service_: stop it first.
  ~Impl() { metrics_.StopServing(); }

  // Start serves with TLS when `tls` is set (mutual TLS when it has a client
  // CA) and requires `auth`'s token when set. The PEM strings are handed to
  // gRPC and not kept here.
  absl::Status Start(std::optional<TlsFiles> tls, std::optional<BearerAuth> auth) {
    const bool use_tls = tls.has_value();
    const bool mtls = use_tls && !tls->client_ca.empty();
    const bool use_auth = auth.has_value();
    if (absl::Status s = CheckPortFree("--address", options_.address); !s.ok()) {
      pool_.Shutdown();
      return s;
    }
    if (absl::Status s = StartMetrics(); !s.ok()) {
      pool_.Shutdown();
      return s;
    }
    std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
    if (tls) {
      grpc::SslServerCredentialsOptions ssl(
          mtls ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
               : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
      ssl.pem_root_certs = std::move(tls->client_ca);
      ssl.pem_key_cert_pairs.push_back({std::move(tls->private_key), std::move(tls->cert_chain)});
      credentials = grpc::SslServerCredentials(ssl);
      tls.reset();
    }
    if (auth) service_.RequireToken(std::move(*auth));
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    builder.AddListeningPort(options_.address, credentials, &port_);
    builder.SetMaxReceiveMessageSize(static_cast<int>(options_.max_message_bytes));
    AddConnectionArguments(&builder);
    builder.RegisterService(&service_);
    if (options_.reflection) builder.RegisterService(&reflection_);
    server_ = builder.BuildAndStart();
    if (server_ == nullptr || port_ == 0) {
      metrics_.StopServing();
      pool_.Shutdown();
      return absl::UnavailableError(absl::StrCat(
          "cannot listen on --address=", options_.address, " (is the port in use?)"));
    }
    if (auto* health = server_->GetHealthCheckService()) {
      // The whole server ("") and the service by name; both go NOT_SERVING
      // when the drain starts (SetServingStatus(false) covers every name).
      health->SetServingStatus("ogskel.v1.Skeletonizer", true);
      health->SetServingStatus(true);
    }
    LogLine(LogLevel::kInfo, "start")
        .Str("version", Version())
        .Str("address", options_.address)
        .Num("port", static_cast<std::uint64_t>(port_))
        .Num("workers", static_cast<std::uint64_t>(pool_.workers()))
        .Num("queue_depth", static_cast<std::uint64_t>(pool_.queue_depth()))
        .Num("max_points", options_.max_points)
        .Num("max_message_bytes", options_.max_message_bytes)
        .Num("memory_budget_bytes", options_.memory_budget_bytes)
        .Num("upload_idle_timeout_s", Seconds(options_.upload_idle_timeout))
        .Num("max_uploads_per_peer", static_cast<std::uint64_t>(options_.max_uploads_per_peer))
        .Num("connection_idle_timeout_s", Seconds(options_.connection_idle_timeout))
        .Num("max_connection_age_s", Seconds(options_.max_connection_age))
        .Bool("reflection", options_.reflection)
        .Num("max_open_files", MaxOpenFiles())
        // Whether, never with what: no file content goes to the log.
        .Bool("tls", use_tls)
        .Bool("mtls", mtls)
        .Bool("auth", use_auth);
    return absl::OkStatus();
  }

  void Shutdown(std::chrono::milliseconds drain) {
    std::lock_guard<std::mutex> lock(shutdown_mu_);
    if (server_ == nullptr) return;
    LogLine(LogLevel::kInfo, "drain")
        .Num("seconds", std::chrono::duration<double>(drain).count())
        .Num("queued", static_cast<std::uint64_t>(pool_.queued()))
        .Num("running", static_cast<std::uint64_t>(pool_.running()));
    if (auto* health = server_->GetHealthCheckService()) health->SetServingStatus(false);
    // Refuses new calls at once; in-flight calls get until the deadline, then
    // gRPC cancels them (their clients get UNAVAILABLE), which cancels their
    // jobs (OnCancel).
    const auto deadline = std::chrono::system_clock::now() + drain;
    service_.BeginDrain(deadline);
    server_->Shutdown(deadline);
    service_.WaitForCalls();
    server_->Wait();
    pool_.Shutdown();
    server_.reset();
    metrics_.StopServing();
    FlushSuppressedLogLines();
    LogLine(LogLevel::kInfo, "stopped");
  }

  int port() const { return port_; }
  std::chrono::milliseconds drain() const { return options_.drain; }
  int workers() const { return pool_.workers(); }
  int metrics_port() const { return metrics_.port(); }

 private:
  // MaxOpenFiles is the soft limit on file descriptors, which bounds the
  // connections (ogskel-server raises it to the hard limit at start).
  static std::uint64_t MaxOpenFiles() {
    rlimit limit{};
    if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return 0;
    return static_cast<std::uint64_t>(limit.rlim_cur);
  }

  static double Seconds(std::chrono::milliseconds d) {
    return std::chrono::duration<double>(d).count();
  }

  // AddConnectionArguments bounds the connections: one listening socket per
  // port (gRPC's SO_REUSEPORT would let a second server share it and take
  // half the connections), idle ones and unfinished handshakes closed after
  // --connection-idle-timeout, every one closed after --max-connection-age
  // (calls on it get the grace to finish) so clients re-resolve and reach
  // replicas started since.
  void AddConnectionArguments(grpc::ServerBuilder* builder) const {
    auto ms = [](std::chrono::milliseconds d) { return static_cast<int>(d.count()); };
    builder->AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
    if (options_.connection_idle_timeout.count() > 0) {
      builder->AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS,
                                  ms(options_.connection_idle_timeout));
      builder->AddChannelArgument(GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS,
                                  ms(options_.connection_idle_timeout));
    }
    if (options_.max_connection_age.count() > 0) {
      builder->AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, ms(options_.max_connection_age));
      builder->AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
                                  ms(options_.max_connection_age_grace));
    }
  }

  // StartMetrics serves /metrics when --metrics-address is set. The load
  // gauges read the same state as GetServerInfo, at scrape time.
  absl::Status StartMetrics() {
    if (options_.metrics_address.empty()) return absl::OkStatus();
    MetricsConfig config;
    config.workers = static_cast<std::uint64_t>(pool_.workers());
    config.queue_capacity = static_cast<std::uint64_t>(pool_.queue_depth());
    config.memory_budget_bytes = budget_.limit();
    config.max_points = options_.max_points;
    absl::Status s = metrics_.Serve(options_.metrics_address, config, [this] {
      LoadSample sample;
      sample.queued = pool_.queued();
      sample.running = pool_.running();
      sample.calls = service_.calls();
      sample.memory_used = budget_.used();
      return sample;
    });
    if (!s.ok()) return s;
    LogLine(LogLevel::kInfo, "metrics")
        .Str("address", options_.metrics_address)
        .Num("port", static_cast<std::uint64_t>(metrics_.port()))
        .Str("path", "/metrics");
    return absl::OkStatus();
  }

  const ServerOptions options_;
  WorkerPool pool_;
  MemoryBudget budget_;
  Metrics metrics_;
  SkeletonizerService service_;
  ReflectionService reflection_;
  int port_ = 0;
  std::mutex shutdown_mu_;
  std::unique_ptr<grpc::Server> server_;
};

absl::StatusOr<std::unique_ptr<Server>> Server::Start(const ServerOptions& options) {
  if (absl::Status s = ValidateServerOptions(options); !s.ok()) return s;
  // The files are read and checked before anything starts, so a bad one is a
  // clear InvalidArgument rather than a failed bind or handshake later.
  std::optional<TlsFiles> tls;
  if (!options.tls_cert_file.empty()) {
    absl::StatusOr<TlsFiles> files =
        LoadTlsFiles(options.tls_cert_file, options.tls_key_file, options.tls_client_ca_file);
    if (!files.ok()) return files.status();
    tls = std::move(*files);
  }
  std::optional<BearerAuth> auth;
  if (!options.auth_token_file.empty()) {
    absl::StatusOr<BearerAuth> a = BearerAuth::FromFile(options.auth_token_file);
    if (!a.ok()) return a.status();
    auth = std::move(*a);
  }
  auto impl = std::make_unique<Impl>(options);
  if (absl::Status s = impl->Start(std::move(tls), std::move(auth)); !s.ok()) return s;
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Server::~Server() { Shutdown(std::chrono::milliseconds(0)); }
int Server::port() const { return impl_->port(); }
int Server::workers() const { return impl_->workers(); }
int Server::metrics_port() const { return impl_->metrics_port(); }
void Server::Shutdown(std::chrono::milliseconds drain) { impl_->Shutdown(drain); }
void Server::Shutdown() { impl_->Shutdown(impl_->drain()); }

}  // namespace ogskel::server
