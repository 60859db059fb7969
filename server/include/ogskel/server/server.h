// ogskel/server/server.h: the ogskel gRPC service (ogskel.v1.Skeletonizer),
// its options and its lifecycle. No gRPC types in this header.
//
//   ServerOptions options;
//   options.address = "127.0.0.1:0";
//   auto server = Server::Start(options);      // listening, SERVING
//   ... (*server)->port() ...
//   (*server)->Shutdown(std::chrono::seconds(30));  // drain, then cancel
//
// Jobs run on a bounded worker pool, never on gRPC's threads; a full queue is
// refused at once with RESOURCE_EXHAUSTED. See skeletonizer.proto for the
// protocol and its errors.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeletonize.h"

namespace ogskel::server {

// SkeletonizeFn is the computation a worker runs: ogskel::skeletonize, or a
// stand-in in tests.
using SkeletonizeFn = std::function<absl::StatusOr<Skeleton>(
    PointCloudView cloud, const SkeletonizeOptions& options, RunControl* control)>;

// ServerOptions: the server's configuration; each field is a flag of
// ogskel-server (shown in brackets).
struct ServerOptions {
  // Address to listen on, host:port [--address]. Port 0 picks a free port
  // (see Server::port()).
  std::string address = "0.0.0.0:50051";
  // Worker threads computing skeletons [--workers]; 0 = hardware cores.
  int workers = 0;
  // Jobs that may wait for a worker beyond those running [--queue-depth];
  // more are refused with RESOURCE_EXHAUSTED.
  int queue_depth = 16;
  // Most points one job may upload [--max-points]; more: INVALID_ARGUMENT.
  // 20 M points are 240 MB on the wire and about 2 GB while computing.
  std::uint64_t max_points = 20'000'000;
  // Largest request message accepted, bytes [--max-message-bytes]; larger:
  // RESOURCE_EXHAUSTED (gRPC's own check). Responses are not limited.
  std::uint64_t max_message_bytes = 4u << 20;
  // Bytes of buffered points (12 per point) all jobs together may hold
  // [--memory-budget-bytes]; a job that would exceed it: RESOURCE_EXHAUSTED.
  std::uint64_t memory_budget_bytes = 1ull << 30;
  // Address of the Prometheus /metrics endpoint, host:port
  // [--metrics-address]; empty = no metrics endpoint. Port 0 picks a free
  // port (see Server::metrics_port()).
  std::string metrics_address;
  // TLS: PEM files of the server's certificate chain and private key
  // [--tls-cert, --tls-key]; both empty = plaintext. With a client CA bundle
  // [--tls-client-ca] clients must present a certificate it signed (mutual
  // TLS).
  std::string tls_cert_file;
  std::string tls_key_file;
  std::string tls_client_ca_file;
  // File holding the bearer token clients must send as
  // `authorization: Bearer <token>` [--auth-token-file]; empty = no token
  // required. Health checks stay open.
  std::string auth_token_file;
  // For tests: the computation run by the workers; null = ogskel::skeletonize.
  SkeletonizeFn skeletonize;
};

// ValidateServerOptions returns InvalidArgument naming the first bad field.
absl::Status ValidateServerOptions(const ServerOptions& options);

// ConfigureLogging sets the process-wide log level (trace, debug, info,
// warn, error, off) and format (text, json) [--log-level, --log-format].
absl::Status ConfigureLogging(const std::string& level, const std::string& format);

// Version is the ogskel version the server reports, e.g. "0.1.0".
const char* Version();

class Server {
 public:
  // Start validates `options`, reads the TLS and token files, binds the
  // address and starts serving (health status SERVING, reflection on).
  // Errors: InvalidArgument for bad options or a TLS/token file that cannot
  // be read or parsed, a key that does not match its certificate (the
  // message names the flag and the file, never their content); Unavailable
  // when the address cannot be bound.
  static absl::StatusOr<std::unique_ptr<Server>> Start(const ServerOptions& options);

  ~Server();  // Shutdown(0) if not done yet
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // port is the bound port (the chosen one when the address asked for 0).
  int port() const;
  // workers is the number of worker threads actually started.
  int workers() const;
  // metrics_port is the bound port of the /metrics endpoint; 0 when
  // metrics_address is empty.
  int metrics_port() const;

  // Shutdown drains the server: health NOT_SERVING, no new calls, uploads,
  // queued and running jobs get up to `drain` to finish; then the rest are
  // cancelled. Returns once every call is done and the workers are joined.
  // Idempotent; thread-safe.
  void Shutdown(std::chrono::milliseconds drain);

  class Impl;

 private:
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogskel::server
