// metrics.h: the server's Prometheus metrics and their /metrics endpoint
// (prometheus-cpp underneath; its headers stay out of this one).
//
// Counters and histograms are fed by the reactors as calls happen; the load
// gauges (queue, workers, calls, memory) are sampled from the server's own
// state when /metrics is scraped, so they cannot drift from GetServerInfo,
// which reads the same state.
//
//   ogskel_jobs_total{code}              finished Skeletonize* calls by gRPC code
//   ogskel_job_duration_seconds          whole call: upload + queue + run
//   ogskel_job_queue_wait_seconds        submitted jobs' wait for a worker
//   ogskel_upload_idle_timeouts_total    uploads ended by --upload-idle-timeout
//   ogskel_points_received_total         points accepted into uploads
//   ogskel_bytes_received_total          serialized request message bytes
//   ogskel_queue_depth, ogskel_workers_busy, ogskel_jobs_in_flight,
//   ogskel_memory_budget_used_bytes      gauges sampled at scrape time
//   ogskel_workers, ogskel_queue_capacity, ogskel_memory_budget_bytes,
//   ogskel_max_points                    the configuration, as gauges
//
// Both histograms use kDurationBuckets (1 ms .. 500 s, 1-2.5-5 steps): a job
// of a few thousand points takes milliseconds, 20 M points minutes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "grpcpp/support/status_code_enum.h"

namespace ogskel::server {

// kDurationBuckets are the upper bounds (seconds) of both histograms' buckets.
extern const std::vector<double> kDurationBuckets;

// LoadSample is the server's load at one moment, read at scrape time.
struct LoadSample {
  std::uint64_t queued = 0;          // jobs waiting for a worker
  std::uint64_t running = 0;         // workers running a job
  std::uint64_t calls = 0;           // Skeletonize* calls being served
  std::uint64_t memory_used = 0;     // bytes of the memory budget in use
};

// MetricsConfig is the configuration exported as constant gauges.
struct MetricsConfig {
  std::uint64_t workers = 0;
  std::uint64_t queue_capacity = 0;
  std::uint64_t memory_budget_bytes = 0;
  std::uint64_t max_points = 0;
};

// Metrics holds the server's metrics. The recording methods are thread-safe
// and cheap (Received: two atomic adds; JobFinished: a counter and one or two
// histogram observations, per call, not per message).
class Metrics {
 public:
  Metrics();
  ~Metrics();  // StopServing()
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // Received counts one request message: its serialized size and the points
  // it added to the job (0 for options or a rejected chunk).
  void Received(std::uint64_t points, std::uint64_t bytes);
  // JobFinished counts one finished Skeletonize* call by the code its client
  // sees and observes its duration; `queue_wait_seconds` < 0 means the job
  // never reached the queue (refused during upload, or cancelled before).
  void JobFinished(grpc::StatusCode code, double seconds, double queue_wait_seconds);
  // UploadIdle counts one upload ended by the idle timeout (its call is
  // also counted by JobFinished, as DEADLINE_EXCEEDED).
  void UploadIdle();

  // Serve starts the HTTP endpoint /metrics on `address` (host:port, port 0
  // picks one; see port()). `sample` is called on the endpoint's threads at
  // each scrape and must stay callable until StopServing(). Unavailable,
  // naming the address, when it cannot be bound. Call at most once.
  absl::Status Serve(const std::string& address, const MetricsConfig& config,
                     std::function<LoadSample()> sample);
  // StopServing closes the endpoint and waits for scrapes in progress.
  // Idempotent.
  void StopServing();
  // port is the endpoint's bound port; 0 when not serving.
  int port() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogskel::server
