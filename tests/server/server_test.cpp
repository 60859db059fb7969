// End-to-end tests of ogskel-server's service: an in-process server on port 0,
// the raw generated stub. No sleeping to wait: futures, condition variables,
// and bounded polling only where the server gives no signal.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <condition_variable>
#include <cstring>
#include <future>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/server/server.h"
#include "ogskel/synthetic/shapes.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "ogskel/v1/status_mapping.h"
#include "service_fixture.h"

namespace ogskel::server {
namespace {

using ::testing::HasSubstr;
using namespace testing_fixture;  // NOLINT: the fixture's helpers

TEST_F(ServerTest, RemoteResultEqualsInProcess) {
  StartServer();
  const std::vector<float> xyz = Scan(synthetic::Shape::kTree, 20000, 3);
  SkeletonizeOptions options;
  options.compute_labels = true;
  auto local = skeletonize(PointCloudView{xyz.data(), xyz.size() / 3}, options);
  ASSERT_TRUE(local.ok()) << local.status();

  const CallResult r = Call(Messages(xyz, 4096, OptionsMessage(0, true, xyz.size() / 3)));
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_THAT(r.response.job_id(), HasSubstr("job-"));
  EXPECT_EQ(r.response.labels_size(), static_cast<int>(xyz.size() / 3));
  ExpectSameSkeleton(FromResponse(r.response), *local);
}

TEST_F(ServerTest, RawModeAndExplicitKMatchInProcess) {
  StartServer();
  const std::vector<float> xyz = Scan(synthetic::Shape::kRing, 8000, 5);
  SkeletonizeOptions options;
  options.raw = true;
  options.octree.max_points_per_leaf = 40;
  auto local = skeletonize(PointCloudView{xyz.data(), xyz.size() / 3}, options);
  ASSERT_TRUE(local.ok()) << local.status();
  SkeletonizeRequest o = OptionsMessage(40);
  o.mutable_options()->set_raw(true);
  const CallResult r = Call(Messages(xyz, 1000, o));
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_EQ(r.response.labels_size(), 0);
  ExpectSameSkeleton(FromResponse(r.response), *local);
}

TEST_F(ServerTest, ChunkSizesGiveIdenticalResults) {
  StartServer();
  const std::vector<float> xyz = Scan(synthetic::Shape::kY, 3000, 11);
  const std::size_t n = xyz.size() / 3;
  const CallResult one = Call(Messages(xyz, 1, OptionsMessage(0, true)));
  const CallResult thousand = Call(Messages(xyz, 1000, OptionsMessage(0, true)));
  const CallResult whole = Call(Messages(xyz, n, OptionsMessage(0, true, n)));
  ASSERT_TRUE(one.status.ok()) << one.status.error_message();
  ASSERT_TRUE(thousand.status.ok()) << thousand.status.error_message();
  ASSERT_TRUE(whole.status.ok()) << whole.status.error_message();
  ExpectSameSkeleton(FromResponse(one.response), FromResponse(whole.response));
  ExpectSameSkeleton(FromResponse(thousand.response), FromResponse(whole.response));
}

struct BadStream {
  const char* name;
  std::vector<SkeletonizeRequest> messages;
  grpc::StatusCode code;
  const char* message;
};


TEST_F(ServerTest, InvalidStreamsGiveTheirCodeAndTheServerKeepsServing) {
  ServerOptions options;
  options.max_points = 5000;
  options.memory_budget_bytes = 1u << 20;
  StartServer(options);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> pts(3 * 10, 1.0f);
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = static_cast<float>(i);
  std::vector<float> with_nan = pts;
  with_nan[3 * 5 + 1] = nan;  // point 5, y
  std::vector<float> with_inf = pts;
  with_inf[3 * 7 + 2] = -inf;  // point 7, z
  SkeletonizeRequest thirteen;
  thirteen.set_points(std::string(13, '\0'));
  SkeletonizeRequest empty_request;
  const std::vector<float> big(3 * 5001, 0.5f);

  const std::vector<BadStream> cases = {
      {"points first", {PointsMessage(pts)}, grpc::INVALID_ARGUMENT, "first message must carry options"},
      {"options twice", {OptionsMessage(), PointsMessage(pts), OptionsMessage()},
       grpc::INVALID_ARGUMENT, "options sent twice"},
      {"13-byte chunk", {OptionsMessage(), thirteen}, grpc::INVALID_ARGUMENT, "not a multiple of 12"},
      {"NaN", {OptionsMessage(), PointsMessage(pts), PointsMessage(with_nan)},
       grpc::INVALID_ARGUMENT, "point 15 has a non-finite y coordinate (NaN)"},
      {"Inf", {OptionsMessage(), PointsMessage(with_inf)}, grpc::INVALID_ARGUMENT,
       "point 7 has a non-finite z coordinate (Inf)"},
      {"more than announced", {OptionsMessage(0, false, 15), PointsMessage(pts), PointsMessage(pts)},
       grpc::INVALID_ARGUMENT, "more points than announced"},
      {"fewer than announced", {OptionsMessage(0, false, 15), PointsMessage(pts)},
       grpc::INVALID_ARGUMENT, "ended after 10 of the 15 points"},
      {"empty cloud", {OptionsMessage()}, grpc::INVALID_ARGUMENT, "empty cloud"},
      {"empty stream", {}, grpc::INVALID_ARGUMENT, "ended without options"},
      {"empty request", {OptionsMessage(), empty_request}, grpc::INVALID_ARGUMENT,
       "neither options nor points"},
      {"max points announced", {OptionsMessage(0, false, 5001)}, grpc::INVALID_ARGUMENT,
       "--max-points=5000"},
      {"max points sent", {OptionsMessage(), PointsMessage(big)}, grpc::INVALID_ARGUMENT,
       "--max-points=5000"},
  };
  for (const BadStream& c : cases) {
    SCOPED_TRACE(c.name);
    const CallResult r = Call(c.messages);
    EXPECT_EQ(r.status.error_code(), c.code) << r.status.error_message();
    EXPECT_THAT(r.status.error_message(), HasSubstr(c.message));
    ExpectServing();
  }
  WaitMemoryFree();
}

TEST_F(ServerTest, MessageLargerThanLimitIsRejected) {
  ServerOptions options;
  options.max_message_bytes = 64 * 1024;
  StartServer(options);
  const std::vector<float> xyz = Scan(synthetic::Shape::kTube, 10000, 2);  // 120 kB
  const CallResult r = Call(Messages(xyz, 10000, OptionsMessage()));
  EXPECT_EQ(r.status.error_code(), grpc::RESOURCE_EXHAUSTED) << r.status.error_message();
  ExpectServing();
}

TEST_F(ServerTest, CancelMidUploadFreesTheJob) {
  ServerOptions options;
  options.workers = 1;
  StartServer(options);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, std::chrono::seconds(60));
  SkeletonizeResponse response;
  auto writer = stub_->Skeletonize(&ctx, &response);
  ASSERT_TRUE(writer->Write(OptionsMessage()));
  for (const auto& m : Messages(small_, 500, OptionsMessage())) {
    if (m.has_points()) {
      ASSERT_TRUE(writer->Write(m));
    }
  }
  ctx.TryCancel();
  EXPECT_EQ(writer->Finish().error_code(), grpc::CANCELLED);
  WaitMemoryFree();
  ExpectServing();
}

TEST_F(ServerTest, CancelMidComputeFreesTheWorker) {
  ServerOptions options;
  options.workers = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 1;
  StartServer(options);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, std::chrono::seconds(120));
  auto blocked = std::async(std::launch::async, [&] { return Call(Messages(small_, 500, OptionsMessage()), &ctx); });
  gate_.WaitStarted(1);
  ctx.TryCancel();
  EXPECT_EQ(blocked.get().status.error_code(), grpc::CANCELLED);
  ExpectServing();  // one worker: it was freed
}

TEST_F(ServerTest, DeadlineWhileRunningCancelsTheRun) {
  ServerOptions options;
  options.workers = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 1;
  StartServer(options);
  grpc::ClientContext ctx;
  // Long enough for the 500-point upload to reach the worker even under TSan
  // on a loaded machine; the gate then holds the run until the deadline.
  SetDeadline(&ctx, std::chrono::seconds(2));
  const CallResult r = Call(Messages(small_, 500, OptionsMessage()), &ctx);
  EXPECT_EQ(r.status.error_code(), grpc::DEADLINE_EXCEEDED);
  {
    std::lock_guard<std::mutex> lock(gate_.mu);
    EXPECT_EQ(gate_.started, 1) << "the deadline passed before the job ran";
  }
  // Should the job never have run, the next one must not inherit its block.
  gate_.Release();
  ExpectServing();
}

TEST_F(ServerTest, DeadlineWhileQueuedDropsTheJob) {
  ServerOptions options;
  options.workers = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 1;
  StartServer(options);
  auto blocked = std::async(std::launch::async, [&] { return Call(Messages(small_, 500, OptionsMessage())); });
  gate_.WaitStarted(1);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, std::chrono::milliseconds(300));
  const CallResult queued = Call(Messages(small_, 500, OptionsMessage()), &ctx);
  EXPECT_EQ(queued.status.error_code(), grpc::DEADLINE_EXCEEDED);
  gate_.Release();
  EXPECT_TRUE(blocked.get().status.ok());
  ExpectServing();
}

TEST_F(ServerTest, FullQueueIsResourceExhaustedAtOnce) {
  ServerOptions options;
  options.workers = 1;
  options.queue_depth = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 1;
  StartServer(options);
  auto running = std::async(std::launch::async, [&] { return Call(Messages(small_, 500, OptionsMessage())); });
  gate_.WaitStarted(1);

  // The second job waits in the queue: its `accepted` event says so.
  grpc::ClientContext stream_ctx;
  SetDeadline(&stream_ctx, std::chrono::seconds(120));
  auto stream = stub_->SkeletonizeStream(&stream_ctx);
  for (const auto& m : Messages(small_, 500, OptionsMessage())) ASSERT_TRUE(stream->Write(m));
  ASSERT_TRUE(stream->WritesDone());
  SkeletonizeEvent event;
  ASSERT_TRUE(stream->Read(&event));
  ASSERT_TRUE(event.has_accepted());
  EXPECT_EQ(event.accepted().queue_position(), 0u);

  // The third finds the queue full.
  grpc::ClientContext refused_ctx;
  SetDeadline(&refused_ctx, std::chrono::seconds(60));
  const CallResult refused = Call(Messages(small_, 500, OptionsMessage()), &refused_ctx);
  EXPECT_EQ(refused.status.error_code(), grpc::RESOURCE_EXHAUSTED);
  EXPECT_EQ(refused_ctx.GetServerTrailingMetadata().count("grpc-retry-pushback-ms"), 1u);
  EXPECT_THAT(refused.status.error_message(), HasSubstr("queue is full"));
  EXPECT_THAT(refused.status.error_message(), HasSubstr("retry"));
  const v1::ServerInfo info = Info();
  EXPECT_EQ(info.running(), 1u);
  EXPECT_EQ(info.queued(), 1u);

  gate_.Release();
  EXPECT_TRUE(running.get().status.ok());
  bool got_result = false;
  while (stream->Read(&event)) got_result = got_result || event.has_result();
  EXPECT_TRUE(got_result);
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(ServerTest, StreamSendsAcceptedProgressAndResult) {
  StartServer();
  const std::vector<float> xyz = Scan(synthetic::Shape::kTree, 20000, 4);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, std::chrono::seconds(120));
  auto stream = stub_->SkeletonizeStream(&ctx);
  for (const auto& m : Messages(xyz, 4096, OptionsMessage())) ASSERT_TRUE(stream->Write(m));
  ASSERT_TRUE(stream->WritesDone());
  std::vector<SkeletonizeEvent> events;
  SkeletonizeEvent e;
  while (stream->Read(&e)) events.push_back(e);
  const grpc::Status status = stream->Finish();
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_GE(events.size(), 2u);
  EXPECT_TRUE(events.front().has_accepted());
  EXPECT_TRUE(events.back().has_result());
  int last_phase = 0;
  double last_fraction = -1;
  for (std::size_t i = 1; i + 1 < events.size(); ++i) {
    ASSERT_TRUE(events[i].has_progress()) << i;
    const int phase = events[i].progress().phase();
    const double fraction = events[i].progress().fraction();
    EXPECT_GE(phase, last_phase);
    if (phase == last_phase) {
      EXPECT_GE(fraction, last_fraction);
    }
    EXPECT_GE(fraction, 0.0);
    EXPECT_LE(fraction, 1.0);
    last_phase = phase;
    last_fraction = fraction;
  }
  auto local = skeletonize(PointCloudView{xyz.data(), xyz.size() / 3});
  ASSERT_TRUE(local.ok());
  ExpectSameSkeleton(FromResponse(events.back().result()), *local);
}

TEST_F(ServerTest, SixteenConcurrentClientsGetCorrectResults) {
  ServerOptions options;
  options.workers = 2;
  options.queue_depth = 16;
  StartServer(options);
  constexpr int kClients = 16;
  std::vector<std::vector<float>> clouds;
  for (int i = 0; i < kClients; ++i) {
    clouds.push_back(Scan(i % 2 ? synthetic::Shape::kRing : synthetic::Shape::kY, 3000, 100 + i));
  }
  std::vector<std::future<CallResult>> calls;
  for (int i = 0; i < kClients; ++i) {
    calls.push_back(std::async(std::launch::async, [&, i] {
      // Each client its own channel, as separate processes would have.
      auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                                         grpc::InsecureChannelCredentials());
      auto stub = v1::Skeletonizer::NewStub(channel);
      grpc::ClientContext ctx;
      SetDeadline(&ctx, std::chrono::seconds(300));
      CallResult r;
      auto writer = stub->Skeletonize(&ctx, &r.response);
      for (const auto& m : Messages(clouds[i], 700, OptionsMessage(0, true))) writer->Write(m);
      writer->WritesDone();
      r.status = writer->Finish();
      return r;
    }));
  }
  for (int i = 0; i < kClients; ++i) {
    SCOPED_TRACE(i);
    const CallResult r = calls[i].get();
    ASSERT_TRUE(r.status.ok()) << r.status.error_message();
    SkeletonizeOptions o;
    o.compute_labels = true;
    auto local = skeletonize(PointCloudView{clouds[i].data(), clouds[i].size() / 3}, o);
    ASSERT_TRUE(local.ok());
    ExpectSameSkeleton(FromResponse(r.response), *local);
  }
}

TEST_F(ServerTest, GetServerInfoReportsConfiguration) {
  ServerOptions options;
  options.workers = 3;
  options.queue_depth = 5;
  options.max_points = 12345;
  options.max_message_bytes = 1 << 20;
  options.memory_budget_bytes = 1 << 24;
  StartServer(options);
  const v1::ServerInfo info = Info();
  EXPECT_EQ(info.version(), Version());
  EXPECT_FALSE(info.version().empty());
  EXPECT_EQ(info.workers(), 3u);
  EXPECT_EQ(info.queue_depth(), 5u);
  EXPECT_EQ(info.limits().max_points(), 12345u);
  EXPECT_EQ(info.limits().max_message_bytes(), 1u << 20);
  EXPECT_EQ(info.limits().memory_budget_bytes(), 1u << 24);
  EXPECT_EQ(info.queued(), 0u);
  EXPECT_EQ(info.running(), 0u);
  EXPECT_EQ(info.memory_used_bytes(), 0u);
}

TEST_F(ServerTest, HealthIsServing) {
  StartServer();
  auto health = grpc::health::v1::Health::NewStub(channel_);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, std::chrono::seconds(30));
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status s = health->Check(&ctx, grpc::health::v1::HealthCheckRequest(), &response);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST_F(ServerTest, ShutdownFinishesRunningJobsWithinTheDrain) {
  ServerOptions options;
  options.workers = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 1;
  StartServer(options);
  auto running = std::async(std::launch::async, [&] { return Call(Messages(small_, 500, OptionsMessage())); });
  gate_.WaitStarted(1);
  auto shutdown = std::async(std::launch::async, [&] { server_->Shutdown(std::chrono::seconds(120)); });
  gate_.Release();
  EXPECT_TRUE(running.get().status.ok());
  shutdown.get();
}

TEST_F(ServerTest, ShutdownCancelsJobsLeftAfterTheDrain) {
  ServerOptions options;
  options.workers = 1;
  options.skeletonize = gate_.Fn();
  gate_.block = 1;
  StartServer(options);
  auto running = std::async(std::launch::async, [&] { return Call(Messages(small_, 500, OptionsMessage())); });
  gate_.WaitStarted(1);
  server_->Shutdown(std::chrono::milliseconds(100));  // the gate is never released
  EXPECT_FALSE(running.get().status.ok());
}

TEST(StatusMapping, CodesAndMessagesRoundTrip) {
  for (int code = 0; code <= 16; ++code) {
    const absl::Status s(static_cast<absl::StatusCode>(code), code == 0 ? "" : "why");
    const absl::Status back = v1::FromGrpcStatus(v1::ToGrpcStatus(s));
    EXPECT_EQ(back, s);
  }
}

}  // namespace
}  // namespace ogskel::server
