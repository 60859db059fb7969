// The /metrics endpoint of an in-process server: scraped over a plain HTTP/1.0
// GET on a socket, before and after real calls through the raw stub.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "absl/status/statusor.h"
#include "grpcpp/grpcpp.h"
#include "ogskel/server/server.h"
#include "ogskel/synthetic/shapes.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "support/gate.h"
#include "support/prometheus.h"

namespace ogskel::server {
namespace {

using ::testing::HasSubstr;
using testing_support::HttpGet;
using testing_support::JobsKey;
using testing_support::Samples;
using v1::SkeletonizeRequest;

// Upload is one job as the messages a client sends: options, then the
// cloud's points in chunks.
struct Upload {
  std::vector<SkeletonizeRequest> messages;
  std::uint64_t points = 0;
  std::uint64_t bytes = 0;  // serialized size of all messages

  static Upload Of(synthetic::Shape shape, std::uint64_t points, std::size_t chunk) {
    synthetic::ScanOptions scan;
    scan.points = points;
    scan.seed = points;
    const std::vector<float> xyz = synthetic::GenerateScan(shape, scan).xyz;
    Upload u = Options();
    for (std::size_t i = 0; i < points; i += chunk) {
      SkeletonizeRequest r;
      v1::EncodePoints(xyz.data() + 3 * i, std::min<std::size_t>(chunk, points - i), r.mutable_points());
      u.Add(std::move(r));
    }
    u.points = points;
    return u;
  }

  // Options is an upload of the options message only.
  static Upload Options() {
    Upload u;
    SkeletonizeRequest r;
    r.mutable_options()->set_client_job_id("metrics-test");
    u.Add(std::move(r));
    return u;
  }

  void Add(SkeletonizeRequest r) {
    bytes += r.ByteSizeLong();
    messages.push_back(std::move(r));
  }
};

class MetricsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* level = std::getenv("OGSKEL_TEST_LOG_LEVEL");
    ASSERT_TRUE(ConfigureLogging(level ? level : "off", "text").ok());
  }

  void StartServer(ServerOptions options) {
    options.address = "127.0.0.1:0";
    options.metrics_address = "127.0.0.1:0";
    auto server = Server::Start(options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    ASSERT_GT(server_->metrics_port(), 0);
    ASSERT_NE(server_->metrics_port(), server_->port());
    stub_ = v1::Skeletonizer::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(server_->port()), grpc::InsecureChannelCredentials()));
  }

  void TearDown() override {
    gate_.Release();
    if (server_) server_->Shutdown(std::chrono::seconds(10));
  }

  Samples Scrape() {
    absl::StatusOr<std::string> text = HttpGet(server_->metrics_port(), "/metrics");
    EXPECT_TRUE(text.ok()) << text.status();
    return Samples::Parse(text.ok() ? *text : "");
  }

  // ScrapeIdle scrapes until the load gauges are all 0 (bounded): a call's
  // end is counted when its reactor is deleted and a worker is free when its
  // task has returned, both just after the client has its answer. The
  // counters it returns come from one more scrape: a scrape is no snapshot
  // (the counters are read before the gauges), so the scrape that first shows
  // a call gone may have read the counters just before that call was counted.
  Samples ScrapeIdle() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    for (;;) {
      Samples s = Scrape();
      if (s.At("ogskel_jobs_in_flight") == 0 && s.At("ogskel_workers_busy") == 0 &&
          s.At("ogskel_queue_depth") == 0 && s.At("ogskel_memory_budget_used_bytes") == 0) {
        return Scrape();
      }
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << "the server never went idle";
        return s;
      }
      std::this_thread::yield();
    }
  }

  grpc::Status Send(const Upload& upload) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    v1::SkeletonizeResponse response;
    auto writer = stub_->Skeletonize(&ctx, &response);
    for (const SkeletonizeRequest& m : upload.messages) {
      if (!writer->Write(m)) break;
    }
    writer->WritesDone();
    return writer->Finish();
  }

  v1::ServerInfo Info() {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::ServerInfo info;
    EXPECT_TRUE(stub_->GetServerInfo(&ctx, v1::GetServerInfoRequest(), &info).ok());
    return info;
  }

  testing_support::Gate gate_;
  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::Skeletonizer::Stub> stub_;
};

TEST(MetricsOff, NoEndpointByDefault) {
  ASSERT_TRUE(ConfigureLogging("off", "text").ok());
  ServerOptions options;
  options.address = "127.0.0.1:0";
  options.workers = 1;
  EXPECT_TRUE(options.metrics_address.empty());
  auto server = Server::Start(options);
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_EQ((*server)->metrics_port(), 0);
}

TEST_F(MetricsTest, CallsRefusedForTheirTokenAreCountedAsUnauthenticated) {
  const std::string token_file =
      testing::TempDir() + "/metrics_token_" + std::to_string(::getpid());
  {
    std::FILE* f = std::fopen(token_file.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("s3cret-token\n", f);
    std::fclose(f);
  }
  ServerOptions options;
  options.workers = 1;
  options.auth_token_file = token_file;
  StartServer(options);
  const Samples before = ScrapeIdle();
  EXPECT_EQ(Send(Upload::Of(synthetic::Shape::kTube, 1500, 500)).error_code(),
            grpc::UNAUTHENTICATED);
  EXPECT_EQ(Send(Upload::Of(synthetic::Shape::kRing, 1500, 500)).error_code(),
            grpc::UNAUTHENTICATED);
  const Samples after = ScrapeIdle();
  EXPECT_EQ(after.At(JobsKey("UNAUTHENTICATED")) - before.At(JobsKey("UNAUTHENTICATED")), 2);
  EXPECT_EQ(after.At(JobsKey("OK")), 0);
  // Refused before any upload was read, and never queued.
  EXPECT_EQ(after.At("ogskel_points_received_total"), 0);
  EXPECT_EQ(after.At("ogskel_job_queue_wait_seconds_count"), 0);
  std::remove(token_file.c_str());
}

TEST_F(MetricsTest, CountersMoveByWhatTheCallsDid) {
  ServerOptions options;
  options.workers = 2;
  options.queue_depth = 7;
  options.max_points = 50'000;
  options.memory_budget_bytes = 1u << 24;
  StartServer(options);

  const Samples before = ScrapeIdle();
  // Every metric is documented, and every code is exported from the start.
  for (const char* name :
       {"ogskel_jobs_total", "ogskel_job_duration_seconds", "ogskel_job_queue_wait_seconds",
        "ogskel_points_received_total", "ogskel_bytes_received_total",
        "ogskel_upload_idle_timeouts_total", "ogskel_queue_depth",
        "ogskel_jobs_in_flight", "ogskel_workers_busy", "ogskel_workers", "ogskel_queue_capacity",
        "ogskel_memory_budget_used_bytes", "ogskel_memory_budget_bytes", "ogskel_max_points"}) {
    SCOPED_TRACE(name);
    ASSERT_EQ(before.help.count(name), 1u);
    EXPECT_FALSE(before.help.at(name).empty());
  }
  for (const char* code : {"OK", "INVALID_ARGUMENT", "RESOURCE_EXHAUSTED", "UNAUTHENTICATED"}) {
    EXPECT_EQ(before.At(JobsKey(code)), 0) << code;
  }
  EXPECT_EQ(before.At("ogskel_points_received_total"), 0);
  EXPECT_EQ(before.At("ogskel_job_duration_seconds_count"), 0);
  EXPECT_EQ(before.At("ogskel_workers"), 2);
  EXPECT_EQ(before.At("ogskel_queue_capacity"), 7);
  EXPECT_EQ(before.At("ogskel_memory_budget_bytes"), 1u << 24);
  EXPECT_EQ(before.At("ogskel_max_points"), 50'000);

  const std::vector<Upload> good = {Upload::Of(synthetic::Shape::kTube, 1500, 500),
                                    Upload::Of(synthetic::Shape::kRing, 3001, 1000),
                                    Upload::Of(synthetic::Shape::kY, 2000, 2000)};
  for (const Upload& u : good) {
    const grpc::Status s = Send(u);
    EXPECT_TRUE(s.ok()) << s.error_message();
  }
  // A chunk that is not whole points: INVALID_ARGUMENT, no point accepted.
  Upload bad = Upload::Options();
  SkeletonizeRequest thirteen;
  thirteen.set_points(std::string(13, '\0'));
  bad.Add(thirteen);
  EXPECT_EQ(Send(bad).error_code(), grpc::INVALID_ARGUMENT);

  const Samples after = ScrapeIdle();
  EXPECT_EQ(after.At(JobsKey("OK")), 3);
  EXPECT_EQ(after.At(JobsKey("INVALID_ARGUMENT")), 1);
  EXPECT_EQ(after.At(JobsKey("RESOURCE_EXHAUSTED")), 0);
  EXPECT_EQ(after.At(JobsKey("CANCELLED")), 0);
  EXPECT_EQ(after.At("ogskel_points_received_total"), 1500 + 3001 + 2000);
  // The server reads every message these streams send, so it counts exactly
  // the bytes the client serialized.
  EXPECT_EQ(after.At("ogskel_bytes_received_total"),
            good[0].bytes + good[1].bytes + good[2].bytes + bad.bytes);
  EXPECT_GT(after.At("ogskel_bytes_received_total"), 12.0 * (1500 + 3001 + 2000));
  EXPECT_EQ(after.At("ogskel_job_duration_seconds_count"), 4);
  EXPECT_EQ(after.At("ogskel_job_duration_seconds_bucket{le=\"+Inf\"}"), 4);
  EXPECT_GT(after.At("ogskel_job_duration_seconds_sum"), 0);
  EXPECT_EQ(after.At("ogskel_job_queue_wait_seconds_count"), 3);  // the bad one never queued
  EXPECT_EQ(after.At("ogskel_queue_depth"), 0);
  EXPECT_EQ(after.At("ogskel_workers_busy"), 0);
  EXPECT_EQ(after.At("ogskel_jobs_in_flight"), 0);
}

TEST_F(MetricsTest, GaugesAgreeWithServerInfoUnderLoad) {
  ServerOptions options;
  options.workers = 1;
  options.queue_depth = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 1;
  StartServer(options);
  const Upload upload = Upload::Of(synthetic::Shape::kTube, 1200, 400);

  auto running = std::async(std::launch::async, [&] { return Send(upload); });
  gate_.WaitStarted(1);
  // The second waits in the queue, announced by its `accepted` event.
  grpc::ClientContext stream_ctx;
  stream_ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  auto stream = stub_->SkeletonizeStream(&stream_ctx);
  for (const SkeletonizeRequest& m : upload.messages) ASSERT_TRUE(stream->Write(m));
  ASSERT_TRUE(stream->WritesDone());
  v1::SkeletonizeEvent event;
  ASSERT_TRUE(stream->Read(&event));
  ASSERT_TRUE(event.has_accepted());
  // The third is refused: the queue is full.
  EXPECT_EQ(Send(upload).error_code(), grpc::RESOURCE_EXHAUSTED);

  // Two calls stay in flight (the refused one's end is counted just after
  // its client has the answer: bounded wait).
  Samples busy = Scrape();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (busy.At("ogskel_jobs_in_flight") != 2 && std::chrono::steady_clock::now() < deadline) {
    busy = Scrape();
  }
  busy = Scrape();  // counters read after the refused call's end (see ScrapeIdle)
  const v1::ServerInfo info = Info();
  EXPECT_EQ(busy.At("ogskel_jobs_in_flight"), 2);
  EXPECT_EQ(busy.At("ogskel_queue_depth"), 1);
  EXPECT_EQ(busy.At("ogskel_workers_busy"), 1);
  EXPECT_EQ(busy.At("ogskel_queue_depth"), info.queued());
  EXPECT_EQ(busy.At("ogskel_workers_busy"), info.running());
  EXPECT_EQ(busy.At("ogskel_memory_budget_used_bytes"), info.memory_used_bytes());
  EXPECT_EQ(busy.At("ogskel_memory_budget_used_bytes"), 2 * 12 * upload.points);
  EXPECT_EQ(busy.At("ogskel_workers"), info.workers());
  EXPECT_EQ(busy.At("ogskel_queue_capacity"), info.queue_depth());
  EXPECT_EQ(busy.At(JobsKey("RESOURCE_EXHAUSTED")), 1);
  EXPECT_EQ(busy.At(JobsKey("OK")), 0);

  gate_.Release();
  EXPECT_TRUE(running.get().ok());
  while (stream->Read(&event)) {
  }
  EXPECT_TRUE(stream->Finish().ok());
  const Samples idle = ScrapeIdle();
  EXPECT_EQ(idle.At(JobsKey("OK")), 2);  // the stream call counts as a job too
  EXPECT_EQ(idle.At("ogskel_job_duration_seconds_count"), 3);
  EXPECT_EQ(idle.At("ogskel_job_queue_wait_seconds_count"), 2);
  // The refused call was refused at its options, before any point.
  EXPECT_EQ(idle.At("ogskel_points_received_total"), 2 * upload.points);
  EXPECT_EQ(idle.At("ogskel_queue_depth"), 0);
  EXPECT_EQ(idle.At("ogskel_workers_busy"), 0);
}

TEST_F(MetricsTest, CancelledAndDeadlineExceededAreCountedByCode) {
  ServerOptions options;
  options.workers = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 2;  // jobs are held until their call ends
  StartServer(options);
  const Upload upload = Upload::Of(synthetic::Shape::kTube, 900, 300);
  auto call = [&](grpc::ClientContext* ctx) {
    v1::SkeletonizeResponse response;
    auto writer = stub_->Skeletonize(ctx, &response);
    for (const SkeletonizeRequest& m : upload.messages) writer->Write(m);
    writer->WritesDone();
    return writer->Finish();
  };
  {
    // Cancelled once the gate holds the job, so the server surely has it.
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    auto cancelled = std::async(std::launch::async, [&] { return call(&ctx); });
    gate_.WaitStarted(1);
    ctx.TryCancel();
    EXPECT_EQ(cancelled.get().error_code(), grpc::CANCELLED);
  }
  {
    // The deadline passes while the gate holds the job, so the server surely
    // has the call. With a 2 s deadline and no wait, one run under ASan on a
    // loaded machine counted no DEADLINE_EXCEEDED job: the deadline can pass
    // before the server has the call at all, and then there is no job to
    // count. 10 s is long against an upload of 900 points.
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    auto expired = std::async(std::launch::async, [&] { return call(&ctx); });
    gate_.WaitStarted(2);
    EXPECT_EQ(expired.get().error_code(), grpc::DEADLINE_EXCEEDED);
  }
  const Samples s = ScrapeIdle();
  SCOPED_TRACE("jobs counted:" + s.NonZero("ogskel_jobs_total{"));
  EXPECT_EQ(s.At(JobsKey("CANCELLED")), 1);
  EXPECT_EQ(s.At(JobsKey("DEADLINE_EXCEEDED")), 1);
  EXPECT_EQ(s.At(JobsKey("OK")), 0);
  EXPECT_EQ(s.At("ogskel_job_duration_seconds_count"), 2);
  EXPECT_EQ(s.At("ogskel_job_queue_wait_seconds_count"), 2);  // both were queued
}

TEST_F(MetricsTest, TakenMetricsPortIsAClearStartupError) {
  ServerOptions options;
  options.workers = 1;
  StartServer(options);
  const std::string taken = "127.0.0.1:" + std::to_string(server_->metrics_port());
  ServerOptions second;
  second.address = "127.0.0.1:0";
  second.workers = 1;
  second.metrics_address = taken;
  auto refused = Server::Start(second);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(refused.status().message(), HasSubstr("--metrics-address=" + taken));

  // Not host:port at all: refused before anything binds.
  second.metrics_address = "not-an-address";
  refused = Server::Start(second);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("--metrics-address=not-an-address"));

  // The first server's endpoint still answers.
  EXPECT_EQ(Scrape().At("ogskel_workers"), 1);
}

}  // namespace
}  // namespace ogskel::server
