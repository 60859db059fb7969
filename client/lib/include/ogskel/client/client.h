// ogskel/client/client.h: the C++ client of the ogskel gRPC service
// (ogskel.v1.Skeletonizer). No gRPC or protobuf types in this header.
//
//   auto client = ogskel::Client::Create("dns:///skel.example:50051");
//   if (!client.ok()) ...
//   ogskel::CallOptions call;
//   call.timeout = std::chrono::seconds(30);
//   absl::StatusOr<ogskel::Skeleton> s = (*client)->Skeletonize(cloud, {}, call);
//
// One Client owns one gRPC channel; it is thread-safe and meant to be shared
// by every thread and reused for every call. Each call streams the cloud in
// chunks (SkeletonizeStream), retries UNAVAILABLE and RESOURCE_EXHAUSTED with
// exponential backoff and jitter (honouring the server's
// grpc-retry-pushback-ms hint) within the call's deadline, and maps the
// result back to the core's types. Errors are the gRPC status codes listed in
// skeletonizer.proto, as absl::Status; UNAUTHENTICATED (missing or wrong
// token) is never retried.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeletonize.h"

namespace ogskel {

// ClientOptions configure a Client (its channel and its retry policy).
struct ClientOptions {
  // Most attempts per call, the first included (1 = never retry). Retries are
  // only made for UNAVAILABLE and RESOURCE_EXHAUSTED and never past the
  // call's deadline.
  int max_attempts = 5;
  // Backoff before retry n (n = 1, 2, ...): min(initial_backoff *
  // backoff_multiplier^(n-1), max_backoff), then scaled by a random factor in
  // [1 - jitter, 1 + jitter]. A grpc-retry-pushback-ms trailer from the
  // server replaces the computed delay (capped at max_pushback).
  std::chrono::milliseconds initial_backoff{100};
  std::chrono::milliseconds max_backoff{5000};
  double backoff_multiplier = 2.0;
  double jitter = 0.2;
  std::chrono::milliseconds max_pushback{10000};
  // Largest message the client sends or receives, bytes. Skeletons with labels
  // of a large cloud are big (4 bytes per point): the default is 1 GiB.
  int max_message_bytes = 1 << 30;
  // gRPC load-balancing policy over the addresses the target resolves to
  // ("round_robin" spreads calls over all of them; "pick_first" uses one).
  std::string load_balancing_policy = "round_robin";

  // TLS: `tls` turns it on; it is implied when any tls_* option is set. The
  // files are read once, by Client::Create.
  bool tls = false;
  // PEM root certificates the server's certificate must chain to; empty =
  // the system's roots (as gRPC finds them).
  std::string tls_ca_file;
  // PEM certificate chain and private key the client presents, for a server
  // requiring mutual TLS; both or neither.
  std::string tls_cert_file;
  std::string tls_key_file;
  // Host name checked against the server's certificate instead of the one
  // in the target (gRPC's ssl_target_name_override): for a target given as
  // an IP address or through a tunnel. Empty = the target's host.
  std::string tls_server_name;
  // Bearer token sent as `authorization: Bearer <token>` with every call
  // (retries, health and server-info included), for a server started with
  // --auth-token-file. Or the file holding it (trailing whitespace, e.g. the
  // newline, is dropped); at most one of the two. Sent over plaintext too
  // when `tls` is off: only do that on a trusted network.
  std::string auth_token;
  std::string auth_token_file;
};

// CancelToken cancels calls from any thread: Cancel() cancels the calls
// using it now (ClientContext::TryCancel; they finish with CANCELLED) and
// every later call made with it at once. The token must outlive the calls
// that use it. Thread-safe.
class CancelToken {
 public:
  CancelToken() = default;
  CancelToken(const CancelToken&) = delete;
  CancelToken& operator=(const CancelToken&) = delete;

  void Cancel();
  bool cancelled() const { return cancelled_.load(std::memory_order_acquire); }

  // For the client's calls: Register runs `on_cancel` when the token is (or
  // already was) cancelled; the returned id is passed to Unregister, after
  // which `on_cancel` is no longer called (Unregister waits if it is running).
  std::uint64_t Register(std::function<void()> on_cancel);
  void Unregister(std::uint64_t id);

 private:
  std::atomic<bool> cancelled_{false};
  std::mutex mu_;  // guards the fields below
  std::uint64_t next_id_ = 1;
  struct Entry {
    std::uint64_t id;
    std::function<void()> fn;
  };
  std::vector<Entry> callbacks_;
};

// CallOptions configure one call.
struct CallOptions {
  // The call's deadline, covering every attempt and backoff: `deadline` when
  // set (not time_point::max()), else now + timeout.
  std::chrono::milliseconds timeout{60000};
  std::chrono::system_clock::time_point deadline = std::chrono::system_clock::time_point::max();
  // Points per upload message (12 bytes each; the default is 768 KiB). Keep
  // it below the server's max_message_bytes / 12 (see ServerInfo).
  std::size_t chunk_points = 65536;
  // Called with the server's events: on_accepted once the job is queued
  // (jobs ahead of it, the server's job id), on_progress while it runs.
  // Called from a gRPC thread, one at a time per call; keep them cheap.
  std::function<void(std::uint32_t queue_position, const std::string& job_id)> on_accepted;
  std::function<void(Phase phase, double fraction)> on_progress;
  // Called before each retry with the failed attempt's status, the attempt
  // number that failed (1 = the first) and the delay before the next one.
  std::function<void(const absl::Status& status, int attempt, std::chrono::milliseconds delay)>
      on_retry;
  // Cancels the call when cancelled; null = not cancellable. Not owned.
  CancelToken* cancel = nullptr;
  // Free text naming the job in the server's log (JobOptions.client_job_id).
  std::string client_job_id;
  // Overrides ClientOptions::max_attempts for this call when > 0.
  int max_attempts = 0;
  // The origin the cloud's points are relative to, in the input's own
  // (e.g. georeferenced) coordinates, double precision: point i is origin +
  // cloud[i]. Sent as JobOptions.origin; the skeleton comes back in the
  // input's coordinates (origin added). See ogskel/formats/local_frame.h for
  // choosing one.
  std::array<double, 3> origin{0, 0, 0};
};

// ServerInfo is the service's ServerInfo message (version, limits, load).
struct ServerInfo {
  std::string version;
  std::uint64_t max_points = 0;
  std::uint64_t max_message_bytes = 0;
  std::uint64_t memory_budget_bytes = 0;
  std::uint32_t workers = 0;
  std::uint32_t queue_depth = 0;
  std::uint32_t queued = 0;
  std::uint32_t running = 0;
  std::uint64_t memory_used_bytes = 0;
};

// HealthStatus is grpc.health.v1.HealthCheckResponse.ServingStatus.
enum class HealthStatus { kUnknown = 0, kServing = 1, kNotServing = 2, kServiceUnknown = 3 };

// HealthStatusName returns "SERVING", "NOT_SERVING", "UNKNOWN" or
// "SERVICE_UNKNOWN".
const char* HealthStatusName(HealthStatus status);

// SkeletonCallback receives the result of an asynchronous call, once, on a
// gRPC thread (or on the calling thread when the call fails before it starts).
using SkeletonCallback = std::function<void(absl::StatusOr<Skeleton>)>;

class Client {
 public:
  // Create makes a client for `target`: "host:port", "dns:///name:port"
  // (every address the name resolves to), "ipv4:a:p,b:p" or "ipv6:[a]:p,...".
  // The channel connects lazily. InvalidArgument for an empty target, bad
  // options, or a TLS or token file that cannot be read or holds no PEM
  // certificate / key / token (the message names the file, never its
  // content).
  static absl::StatusOr<std::unique_ptr<Client>> Create(std::string target,
                                                        ClientOptions options = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Skeletonize sends `cloud` with `options` to the service and waits for the
  // skeleton (the same as ogskel::skeletonize would give in process, with
  // call.origin added to the positions). Every option is sent (those that
  // differ from the defaults, as JobOptions fields).
  absl::StatusOr<Skeleton> Skeletonize(PointCloudView cloud, const SkeletonizeOptions& options,
                                       const CallOptions& call = {});

  // SkeletonizeAsync starts the same call without blocking and calls `done`
  // with the result. No thread waits for the call. `cloud`'s storage and
  // call.cancel must stay valid until `done` has been called (the client
  // re-reads the points for each attempt).
  void SkeletonizeAsync(PointCloudView cloud, const SkeletonizeOptions& options,
                        const CallOptions& call, SkeletonCallback done);
  // The same, returning a future.
  std::future<absl::StatusOr<Skeleton>> SkeletonizeAsync(PointCloudView cloud,
                                                         const SkeletonizeOptions& options,
                                                         const CallOptions& call = {});

  // GetServerInfo returns the server's version, limits and load (one server:
  // with several addresses, the one the balancer picks). No retries.
  absl::StatusOr<ServerInfo> GetServerInfo(const CallOptions& call = {});

  // CheckHealth asks grpc.health.v1.Health/Check about `service` ("" = the
  // whole server, or "ogskel.v1.Skeletonizer"). The status is an RPC error
  // (UNAVAILABLE when nothing listens); a server answering NOT_SERVING is OK
  // with that value.
  absl::StatusOr<HealthStatus> CheckHealth(const std::string& service = "",
                                           const CallOptions& call = {});

  const std::string& target() const;

  class Impl;

 private:
  explicit Client(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogskel
