// ogskel/server/server.h: the ogskel gRPC service (ogskel.v1.Skeletonizer)
// and its lifecycle; its configuration is in options.h. No gRPC types in this
// header.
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
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ogskel/server/options.h"

namespace ogskel::server {

// ConfigureLogging sets the process-wide log level (trace, debug, info,
// warn, error, off) and format (text, json) [--log-level, --log-format].
absl::Status ConfigureLogging(const LogOptions& options);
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
  // The same with ServerOptions::drain.
  void Shutdown();

  class Impl;

 private:
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogskel::server
