#include "metrics.h"

#include <array>
#include <exception>
#include <utility>

#include "absl/strings/str_cat.h"
#include "ogskel/v1/status_mapping.h"
#include "prometheus/collectable.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/family.h"
#include "prometheus/histogram.h"
#include "prometheus/metric_family.h"
#include "prometheus/registry.h"

namespace ogskel::server {

const std::vector<double> kDurationBuckets = {
    0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
    1,     2.5,    5,     10,   25,    50,   100, 250,  500,
};

namespace {

// The gRPC codes 0 (OK) .. 16 (UNAUTHENTICATED): one counter each, created up
// front so that every code is exported (at 0) from the start and finishing a
// call needs no label lookup.
constexpr int kCodes = grpc::StatusCode::UNAUTHENTICATED + 1;

prometheus::MetricFamily GaugeFamily(std::string name, std::string help, std::uint64_t value) {
  prometheus::ClientMetric metric;
  metric.gauge.value = static_cast<double>(value);
  return prometheus::MetricFamily{std::move(name), std::move(help),
                                  prometheus::MetricType::Gauge, {std::move(metric)}};
}

// LoadGauges are the gauges read at scrape time: the load from `sample` (the
// same state GetServerInfo reports) and the configuration.
class LoadGauges final : public prometheus::Collectable {
 public:
  LoadGauges(const MetricsConfig& config, std::function<LoadSample()> sample)
      : config_(config), sample_(std::move(sample)) {}

  std::vector<prometheus::MetricFamily> Collect() const override {
    const LoadSample s = sample_();
    return {
        GaugeFamily("ogskel_queue_depth",
                    "Jobs waiting in the queue for a worker (ServerInfo.queued).", s.queued),
        GaugeFamily("ogskel_workers_busy",
                    "Workers running a job (ServerInfo.running).", s.running),
        GaugeFamily("ogskel_jobs_in_flight",
                    "Skeletonize and SkeletonizeStream calls being served: uploading, queued, "
                    "running or sending the result.",
                    s.calls),
        GaugeFamily("ogskel_memory_budget_used_bytes",
                    "Bytes of buffered points all jobs hold against the memory budget "
                    "(ServerInfo.memory_used_bytes).",
                    s.memory_used),
        GaugeFamily("ogskel_workers", "Worker threads computing skeletons (--workers).",
                    config_.workers),
        GaugeFamily("ogskel_queue_capacity",
                    "Jobs that may wait for a worker before more are refused with "
                    "RESOURCE_EXHAUSTED (--queue-depth).",
                    config_.queue_capacity),
        GaugeFamily("ogskel_memory_budget_bytes",
                    "Bytes of buffered points all jobs together may hold "
                    "(--memory-budget-bytes).",
                    config_.memory_budget_bytes),
        GaugeFamily("ogskel_max_points", "Most points one job may upload (--max-points).",
                    config_.max_points),
    };
  }

 private:
  const MetricsConfig config_;
  const std::function<LoadSample()> sample_;
};

}  // namespace

class Metrics::Impl {
 public:
  Impl()
      : registry_(std::make_shared<prometheus::Registry>()),
        points_(prometheus::BuildCounter()
                    .Name("ogskel_points_received_total")
                    .Help("Points received in Skeletonize* uploads and accepted into a job's "
                          "buffer (a rejected chunk does not count).")
                    .Register(*registry_)
                    .Add({})),
        idle_(prometheus::BuildCounter()
                  .Name("ogskel_upload_idle_timeouts_total")
                  .Help("Uploads ended because they sent nothing for --upload-idle-timeout; "
                        "their memory reservation was freed (the calls are in "
                        "ogskel_jobs_total{code=\"DEADLINE_EXCEEDED\"} too).")
                  .Register(*registry_)
                  .Add({})),
        bytes_(prometheus::BuildCounter()
                   .Name("ogskel_bytes_received_total")
                   .Help("Bytes of Skeletonize* request messages received (serialized "
                         "protobuf size, every message counted, rejected ones too).")
                   .Register(*registry_)
                   .Add({})),
        duration_(prometheus::BuildHistogram()
                      .Name("ogskel_job_duration_seconds")
                      .Help("Duration of finished Skeletonize* calls, seconds, from the call's "
                            "start to its status: upload + queue wait + run (+ result).")
                      .Register(*registry_)
                      .Add({}, kDurationBuckets)),
        queue_wait_(prometheus::BuildHistogram()
                        .Name("ogskel_job_queue_wait_seconds")
                        .Help("Time submitted jobs waited in the queue for a worker, seconds "
                              "(jobs dropped from the queue by a cancel or shutdown included).")
                        .Register(*registry_)
                        .Add({}, kDurationBuckets)) {
    auto& jobs = prometheus::BuildCounter()
                     .Name("ogskel_jobs_total")
                     .Help("Finished Skeletonize* calls by the gRPC status code their client "
                           "received (OK, INVALID_ARGUMENT, RESOURCE_EXHAUSTED, ...).")
                     .Register(*registry_);
    for (int c = 0; c < kCodes; ++c) {
      jobs_[c] = &jobs.Add({{"code", v1::GrpcCodeName(static_cast<grpc::StatusCode>(c))}});
    }
  }

  ~Impl() { StopServing(); }

  void Received(std::uint64_t points, std::uint64_t bytes) {
    if (points > 0) points_.Increment(static_cast<double>(points));
    bytes_.Increment(static_cast<double>(bytes));
  }

  void UploadIdle() { idle_.Increment(); }

  void JobFinished(grpc::StatusCode code, double seconds, double queue_wait_seconds) {
    const int c = static_cast<int>(code);
    jobs_[(c >= 0 && c < kCodes) ? c : grpc::StatusCode::UNKNOWN]->Increment();
    duration_.Observe(seconds);
    if (queue_wait_seconds >= 0) queue_wait_.Observe(queue_wait_seconds);
  }

  absl::Status Serve(const std::string& address, const MetricsConfig& config,
                     std::function<LoadSample()> sample) {
    gauges_ = std::make_shared<LoadGauges>(config, std::move(sample));
    try {
      exposer_ = std::make_unique<prometheus::Exposer>(address, /*num_threads=*/2);
    } catch (const std::exception& e) {
      // civetweb (inside the Exposer) throws when it cannot bind.
      return absl::UnavailableError(absl::StrCat(
          "cannot serve metrics on --metrics-address=", address,
          " (host:port, e.g. 0.0.0.0:9090; is the port free and the address this host's?): ", e.what()));
    }
    exposer_->RegisterCollectable(registry_);
    exposer_->RegisterCollectable(gauges_);
    const std::vector<int> ports = exposer_->GetListeningPorts();
    port_ = ports.empty() ? 0 : ports.front();
    return absl::OkStatus();
  }

  // The Exposer's destructor stops civetweb and joins its threads, so no
  // scrape runs `sample` after this returns.
  void StopServing() { exposer_.reset(); }

  int port() const { return port_; }

 private:
  const std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Counter& points_;
  prometheus::Counter& idle_;
  prometheus::Counter& bytes_;
  prometheus::Histogram& duration_;
  prometheus::Histogram& queue_wait_;
  std::array<prometheus::Counter*, kCodes> jobs_{};
  std::shared_ptr<LoadGauges> gauges_;
  int port_ = 0;
  std::unique_ptr<prometheus::Exposer> exposer_;  // last: destroyed first
};

Metrics::Metrics() : impl_(std::make_unique<Impl>()) {}
Metrics::~Metrics() = default;

void Metrics::Received(std::uint64_t points, std::uint64_t bytes) {
  impl_->Received(points, bytes);
}

void Metrics::JobFinished(grpc::StatusCode code, double seconds, double queue_wait_seconds) {
  impl_->JobFinished(code, seconds, queue_wait_seconds);
}

void Metrics::UploadIdle() { impl_->UploadIdle(); }

absl::Status Metrics::Serve(const std::string& address, const MetricsConfig& config,
                            std::function<LoadSample()> sample) {
  return impl_->Serve(address, config, std::move(sample));
}

void Metrics::StopServing() { impl_->StopServing(); }
int Metrics::port() const { return impl_->port(); }

}  // namespace ogskel::server
