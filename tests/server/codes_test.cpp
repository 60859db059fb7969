// The code a job is logged and counted with (the job log line and
// ogskel_jobs_total{code}) is the code its client got, also when the call
// was ended by gRPC rather than by the service: a message over
// --max-message-bytes, the drain's cancellation, the upload idle timeout.
// An in-process server with /metrics on 127.0.0.1:0 and its JSON log
// captured from stderr.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ogskel/v1/status_mapping.h"
#include "service_fixture.h"
#include "support/json_log.h"
#include "support/prometheus.h"
#include "support/stderr_capture.h"

namespace ogskel::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace testing_fixture;  // NOLINT: the fixture's helpers
using testing_support::HttpGet;
using testing_support::JobsKey;
using testing_support::JsonField;
using testing_support::JsonLogLines;
using testing_support::Samples;
using testing_support::StderrCapture;

class CodesTest : public ServerTest {
 protected:
  void SetUp() override {
    capture_ = std::make_unique<StderrCapture>(fs::path(::testing::TempDir()) /
                                               ("ogskel_codes_" + std::to_string(::getpid())));
    ASSERT_TRUE(ConfigureLogging("info", "json").ok());
  }
  void TearDown() override {
    ServerTest::TearDown();
    StopCapture();
  }

  void Start(ServerOptions options) {
    options.metrics_address = "127.0.0.1:0";
    options.skeletonize = gate_.Fn();
    StartServer(options);
  }

  // StopCapture returns the log so far and ends the capture.
  std::string StopCapture() {
    if (capture_) {
      log_ = capture_->Stop();
      capture_.reset();
      EXPECT_TRUE(ConfigureLogging("off", "text").ok());
    }
    return log_;
  }

  // ScrapeOnce: one scrape of /metrics, parsed.
  absl::StatusOr<Samples> ScrapeOnce() {
    absl::StatusOr<std::string> text = HttpGet(server_->metrics_port(), "/metrics");
    if (!text.ok()) return text.status();
    return Samples::Parse(*text);
  }

  // ScrapeUntil scrapes /metrics until `done` holds for the scrape (a failed
  // one included: `done` decides what it means), or false after 30 s. `last`
  // gets the last samples scraped (none for a failed scrape).
  bool ScrapeUntil(const std::function<bool(const absl::StatusOr<Samples>&)>& done, Samples* last = nullptr) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    for (;;) {
      absl::StatusOr<Samples> scrape = ScrapeOnce();
      const bool ok = done(scrape);
      if (last) *last = scrape.ok() ? *std::move(scrape) : Samples{};
      if (ok) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::yield();
    }
  }

  // ScrapeIdle scrapes until no call is in flight: a call's end is counted
  // before its client has the answer, its reactor deleted just after. A
  // failed scrape fails the test. The counters it returns come from one more
  // scrape: a scrape is no snapshot (the counters are read before the
  // gauges), so the scrape that first shows a call gone may have read the
  // counters just before that call was counted.
  Samples ScrapeIdle() {
    Samples s;
    const bool idle = ScrapeUntil(
        [](const absl::StatusOr<Samples>& x) {
          EXPECT_TRUE(x.ok()) << x.status();
          return !x.ok() || x->At("ogskel_jobs_in_flight") == 0;
        },
        &s);
    EXPECT_TRUE(idle) << "calls stayed in flight";
    if (!idle) return s;
    absl::StatusOr<Samples> again = ScrapeOnce();
    EXPECT_TRUE(again.ok()) << again.status();
    return again.ok() ? *std::move(again) : Samples{};
  }

  // WaitServerHasTheCall scrapes until the server serves a call (with no
  // other call in flight, the test's own); a failed scrape is tried again. A
  // client's Write returns once gRPC has the message, before the server may
  // have seen the call at all; a call cancelled that early never reaches the
  // service, so it is neither served nor counted.
  void WaitServerHasTheCall() {
    ASSERT_TRUE(ScrapeUntil(
        [](const absl::StatusOr<Samples>& x) { return x.ok() && x->At("ogskel_jobs_in_flight") >= 1; }))
        << "the server never saw the call";
  }

  // JobCodes are the codes of the job log lines, in order.
  std::vector<std::string> JobCodes(const std::string& log) {
    std::vector<std::string> codes;
    for (const std::string& line : JsonLogLines(log, "job")) codes.push_back(JsonField(line, "code"));
    return codes;
  }

  std::unique_ptr<StderrCapture> capture_;
  std::string log_;
};

TEST_F(CodesTest, AnOversizedMessageIsCountedAsItsClientSawItAndTheCutCloudNeverRuns) {
  ServerOptions options;
  options.max_message_bytes = 64 * 1024;
  Start(options);
  const std::vector<float> xyz = Scan(synthetic::Shape::kTube, 11000, 3);
  // Valid chunks first, then one of 120 kB: gRPC refuses that message and
  // ends the call. With the size announced the rest is missing; without it,
  // the points received so far would look like a whole (smaller) cloud.
  for (std::uint64_t announced : {std::uint64_t{11000}, std::uint64_t{0}}) {
    SCOPED_TRACE(announced);
    std::vector<SkeletonizeRequest> messages = Messages(
        std::vector<float>(xyz.begin(), xyz.begin() + 3 * 1000), 500,
        OptionsMessage(0, false, announced));
    SkeletonizeRequest huge;
    v1::EncodePoints(xyz.data() + 3 * 1000, 10000, huge.mutable_points());
    messages.push_back(huge);
    const CallResult r = Call(messages);
    EXPECT_EQ(r.status.error_code(), grpc::RESOURCE_EXHAUSTED) << r.status.error_message();
  }
  const Samples s = ScrapeIdle();
  EXPECT_EQ(s.At(JobsKey("RESOURCE_EXHAUSTED")), 2);
  EXPECT_EQ(s.At(JobsKey("INVALID_ARGUMENT")), 0);
  EXPECT_EQ(s.At(JobsKey("CANCELLED")), 0);
  EXPECT_EQ(s.At("ogskel_job_queue_wait_seconds_count"), 0);  // never queued
  EXPECT_EQ(gate_.Jobs(), 0) << "a truncated cloud ran";
  ExpectServing();
  server_->Shutdown(std::chrono::seconds(10));
  const std::string log = StopCapture();
  EXPECT_THAT(JobCodes(log), ::testing::ElementsAre("RESOURCE_EXHAUSTED", "RESOURCE_EXHAUSTED", "OK"))
      << log;
}

TEST_F(CodesTest, AnUploadItsClientCancelsIsCountedAsCancelledNotAsCut) {
  Start({});
  // Cancelled while the server waits for the next message, and while it
  // has a message in hand (many small ones): CANCELLED either way, never
  // taken for gRPC cutting the call.
  auto stalled = Stall(OptionsMessage(0, false, 1000));
  WaitMemoryUsed(12 * 1000);
  stalled->ctx.TryCancel();
  EXPECT_EQ(stalled->Finish().error_code(), grpc::CANCELLED);
  ScrapeIdle();  // so that the next call is the only one in flight
  const std::vector<float> xyz = Scan(synthetic::Shape::kTube, 20000, 4);
  for (int round = 0; round < 5; ++round) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, std::chrono::seconds(60));
    SkeletonizeResponse response;
    auto writer = stub_->Skeletonize(&ctx, &response);
    int written = 0;
    for (const auto& m : Messages(xyz, 7, OptionsMessage())) {
      if (!writer->Write(m)) break;
      if (++written == 200 + 300 * round) {
        WaitServerHasTheCall();
        ctx.TryCancel();
      }
    }
    EXPECT_EQ(writer->Finish().error_code(), grpc::CANCELLED);
    ScrapeIdle();
  }
  const Samples s = ScrapeIdle();
  const std::string counted = s.NonZero("ogskel_jobs_total{");
  EXPECT_EQ(s.At(JobsKey("CANCELLED")), 6) << counted;
  EXPECT_EQ(s.At(JobsKey("RESOURCE_EXHAUSTED")), 0) << counted;
  EXPECT_EQ(gate_.Jobs(), 0);
}

TEST_F(CodesTest, JobsCutByTheDrainAreLoggedAsUnavailableAsTheirClientsSawThem) {
  ServerOptions options;
  options.workers = 1;
  options.queue_depth = 1;
  Start(options);
  gate_.block = 1;
  auto running = std::async(std::launch::async, [&] { return Call(Messages(small_, 500, OptionsMessage())); });
  gate_.WaitStarted(1);
  // The second waits in the queue (its `accepted` event says so).
  grpc::ClientContext ctx;
  SetDeadline(&ctx, std::chrono::seconds(120));
  auto stream = stub_->SkeletonizeStream(&ctx);
  for (const auto& m : Messages(small_, 500, OptionsMessage())) ASSERT_TRUE(stream->Write(m));
  ASSERT_TRUE(stream->WritesDone());
  SkeletonizeEvent event;
  ASSERT_TRUE(stream->Read(&event));
  ASSERT_TRUE(event.has_accepted());

  server_->Shutdown(std::chrono::milliseconds(100));  // the gate is never released
  const grpc::StatusCode running_code = running.get().status.error_code();
  while (stream->Read(&event)) {
  }
  const grpc::StatusCode queued_code = stream->Finish().error_code();
  EXPECT_EQ(running_code, grpc::UNAVAILABLE);
  EXPECT_EQ(queued_code, grpc::UNAVAILABLE);
  const std::string log = StopCapture();
  std::vector<std::string> codes = JobCodes(log);
  std::sort(codes.begin(), codes.end());
  EXPECT_THAT(codes, ::testing::ElementsAre(v1::GrpcCodeName(running_code),
                                            v1::GrpcCodeName(queued_code)))
      << log;
  EXPECT_THAT(log, Not(HasSubstr("the client cancelled")));
}

TEST_F(CodesTest, AnIdleUploadIsCountedAndLogged) {
  ServerOptions options;
  options.upload_idle_timeout = std::chrono::milliseconds(300);
  Start(options);
  auto stalled = Stall(OptionsMessage(0, false, 1000), std::chrono::seconds(20));
  const grpc::Status status = stalled->Finish();
  EXPECT_EQ(status.error_code(), grpc::DEADLINE_EXCEEDED);
  const Samples s = ScrapeIdle();
  EXPECT_EQ(s.At("ogskel_upload_idle_timeouts_total"), 1);
  EXPECT_EQ(s.At(JobsKey("DEADLINE_EXCEEDED")), 1);
  EXPECT_EQ(s.At("ogskel_memory_budget_used_bytes"), 0);
  server_->Shutdown(std::chrono::seconds(10));
  const std::string log = StopCapture();
  const std::vector<std::string> jobs = JsonLogLines(log, "job");
  ASSERT_EQ(jobs.size(), 1u) << log;
  EXPECT_EQ(JsonField(jobs[0], "code"), "DEADLINE_EXCEEDED");
  EXPECT_THAT(JsonField(jobs[0], "message"), HasSubstr("--upload-idle-timeout"));
}

}  // namespace
}  // namespace ogskel::server
