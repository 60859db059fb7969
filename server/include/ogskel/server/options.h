// ogskel/server/options.h: the configuration of ogskel-server. Each field of
// ServerOptions is a flag of ogskel-server (shown in brackets); its default
// here is the flag's default (server/main.cpp reads them from
// ServerOptions{}), so each default is written once. No gRPC types here.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "absl/status/status.h"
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

struct ServerOptions {
  // Address to listen on, host:port [--address]: an IPv4 address, [IPv6] or
  // a host name, port 0 .. 65535. Port 0 picks a free port (see
  // Server::port()). A port another process listens on is an error at start
  // (gRPC's SO_REUSEPORT is off, so two servers never share a port).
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
  // [--memory-budget-bytes]; a job that would exceed it now:
  // RESOURCE_EXHAUSTED (retry later); one that needs more than all of it:
  // INVALID_ARGUMENT (it can never fit).
  std::uint64_t memory_budget_bytes = 1ull << 30;

  // An upload (a Skeletonize* call still receiving its cloud) that adds no
  // options or points for this long is ended with DEADLINE_EXCEEDED and its
  // memory reservation freed [--upload-idle-timeout, seconds]; 0 = never.
  // Counted in ogskel_upload_idle_timeouts_total and logged.
  std::chrono::milliseconds upload_idle_timeout{30'000};
  // Most uploads one peer (client IP address, any port) may have in progress
  // at once [--max-uploads-per-peer]; one more is refused at once with
  // RESOURCE_EXHAUSTED. 0 = no limit. Behind a proxy or a NAT every client
  // is the same peer: raise it or set 0 there.
  int max_uploads_per_peer = 32;
  // A connection without calls for this long is closed (GOAWAY; clients
  // reconnect when they next call), and so is one that has not finished its
  // handshake by then [--connection-idle-timeout, seconds]; 0 = never (and
  // gRPC's 120 s handshake limit).
  std::chrono::milliseconds connection_idle_timeout{60'000};
  // Connections are closed (GOAWAY) after this age, +-10 % jitter, so that
  // long-lived clients re-resolve the service's name and reach replicas
  // started since [--max-connection-age, seconds]; 0 = never.
  std::chrono::milliseconds max_connection_age{300'000};
  // After that, calls in flight on the old connection get this long to
  // finish before it is cut [--max-connection-age-grace, seconds]: the CLI's
  // default --timeout, so no job it starts is cut.
  std::chrono::milliseconds max_connection_age_grace{600'000};
  // On Shutdown() without an argument (ogskel-server on SIGTERM/SIGINT):
  // time uploads, queued and running jobs get to finish before they are
  // cancelled [--drain-seconds].
  std::chrono::milliseconds drain{30'000};

  // Address of the Prometheus /metrics endpoint, host:port
  // [--metrics-address]; empty = no metrics endpoint. Port 0 picks a free
  // port (see Server::metrics_port()). Plain HTTP without authentication,
  // also when TLS and a token are on: bind it to loopback or to an address
  // only the cluster reaches.
  std::string metrics_address;
  // Serve grpc.reflection.v1alpha.ServerReflection (for grpcurl and the
  // like) [--reflection]. With a token (--auth-token-file) it needs the
  // token too.
  bool reflection = true;

  // TLS: PEM files of the server's certificate chain and private key
  // [--tls-cert, --tls-key]; both empty = plaintext. With a client CA bundle
  // [--tls-client-ca] clients must present a certificate it signed (mutual
  // TLS). Only regular files are read; a key readable by other users is
  // warned about in the log.
  std::string tls_cert_file;
  std::string tls_key_file;
  std::string tls_client_ca_file;
  // File holding the bearer token clients must send as
  // `authorization: Bearer <token>` [--auth-token-file]; empty = no token
  // required. Health checks stay open; reflection needs the token too. A
  // regular file; warned about when other users can read it.
  std::string auth_token_file;

  // For tests: the computation run by the workers; null = ogskel::skeletonize.
  SkeletonizeFn skeletonize;
};

// LogOptions are the process-wide log settings (see ConfigureLogging in
// server.h).
struct LogOptions {
  // trace, debug, info, warn, error or off [--log-level].
  std::string level = "info";
  // text, or json: one object per line [--log-format].
  std::string format = "text";
};

// ValidateServerOptions returns InvalidArgument naming the first bad field
// (by its flag), e.g. "--address=127.0.0.1:99999: the port must be 0 ..
// 65535".
absl::Status ValidateServerOptions(const ServerOptions& options);

}  // namespace ogskel::server
