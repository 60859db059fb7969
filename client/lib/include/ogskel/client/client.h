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
// token) is never retried. The options are in options.h, CancelToken in
// cancel_token.h.
#pragma once

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ogskel/client/cancel_token.h"
#include "ogskel/client/options.h"
#include "ogskel/core/point_cloud.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeletonize.h"

namespace ogskel {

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
