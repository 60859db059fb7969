// ogskel/client/options.h: the configuration of an ogskel::Client
// (ClientOptions: its channel, security and retries) and of one call
// (CallOptions). No gRPC types here.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "absl/status/status.h"
#include "ogskel/client/cancel_token.h"
#include "ogskel/core/run_control.h"

namespace ogskel {

// RetryPolicy says how a call retries: after UNAVAILABLE (the server is
// unreachable, restarting or draining) and RESOURCE_EXHAUSTED (busy: its
// queue or memory budget is full for now), never after other errors, and
// never past the call's deadline. The defaults keep trying until the
// deadline, so a call with a long --timeout outlives a server restart or a
// busy spell, while the backoff stays short enough that a freed server does
// not idle while its clients wait.
struct RetryPolicy {
  // Most attempts, the first included; 0 = no limit but the deadline,
  // 1 = never retry.
  int max_attempts = 0;
  // Backoff before retry n (n = 1, 2, ...): min(initial_backoff *
  // backoff_multiplier^(n-1), max_backoff), then scaled by a random factor in
  // [1 - jitter, 1 + jitter]. A grpc-retry-pushback-ms trailer from the
  // server (its estimate of when a worker is free) replaces the computed
  // delay, capped at max_pushback.
  std::chrono::milliseconds initial_backoff{100};
  std::chrono::milliseconds max_backoff{2000};
  double backoff_multiplier = 2.0;
  double jitter = 0.2;
  std::chrono::milliseconds max_pushback{10000};
};

// ValidateRetryPolicy returns InvalidArgument naming the first bad field.
absl::Status ValidateRetryPolicy(const RetryPolicy& policy);

// ClientOptions configure a Client (its channel and its security).
struct ClientOptions {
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
  // How the call retries (see RetryPolicy): by default until the deadline.
  RetryPolicy retry;
  // The origin the cloud's points are relative to, in the input's own
  // (e.g. georeferenced) coordinates, double precision: point i is origin +
  // cloud[i]. Sent as JobOptions.origin; the skeleton comes back in the
  // input's coordinates (origin added). See ogskel/formats/local_frame.h for
  // choosing one.
  std::array<double, 3> origin{0, 0, 0};
};

}  // namespace ogskel
