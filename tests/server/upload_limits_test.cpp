// What bounds an upload, end to end on an in-process server: the idle
// timeout (an upload that stops sending is ended and its budget freed), the
// per-peer limit on uploads in progress, and the memory budget (a job that
// does not fit now is told to retry; one that can never fit is told so at
// once). No sleeping: each call waits for the server's answer, bounded by its
// deadline.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "service_fixture.h"

namespace ogskel::server {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using namespace testing_fixture;  // NOLINT: the fixture's helpers

using UploadLimitsTest = ServerTest;

TEST_F(UploadLimitsTest, AnUploadThatStopsSendingIsEndedAndItsBudgetFreed) {
  ServerOptions options;
  options.upload_idle_timeout = std::chrono::milliseconds(300);
  StartServer(options);
  const std::vector<float> pts = Scan(synthetic::Shape::kTube, 2000, 1);

  // Options announcing a cloud (its budget is reserved), then nothing.
  // Without the idle timeout the call would last until its own deadline
  // (20 s), which the client reports with another message.
  auto announced = Stall(OptionsMessage(0, false, 2000), std::chrono::seconds(20));
  // Options and part of the points, then nothing.
  auto partial = Stall(OptionsMessage(0, false, 2000), std::chrono::seconds(20));
  ASSERT_TRUE(partial->writer->Write(Messages(pts, 500, OptionsMessage())[1]));
  // Not even the options.
  auto silent = std::make_unique<Stalled>();
  SetDeadline(&silent->ctx, std::chrono::seconds(20));
  silent->writer = stub_->Skeletonize(&silent->ctx, &silent->response);

  for (Stalled* s : {announced.get(), partial.get(), silent.get()}) {
    const grpc::Status status = s->Finish();
    EXPECT_EQ(status.error_code(), grpc::DEADLINE_EXCEEDED) << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr("--upload-idle-timeout=0.3"));
  }
  WaitMemoryFree();
  ExpectServing();  // an upload that keeps sending is not cut
}

TEST_F(UploadLimitsTest, TheStreamMethodEndsAnIdleUploadToo) {
  ServerOptions options;
  options.upload_idle_timeout = std::chrono::milliseconds(300);
  StartServer(options);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, std::chrono::seconds(20));
  auto stream = stub_->SkeletonizeStream(&ctx);
  ASSERT_TRUE(stream->Write(OptionsMessage(0, false, 5000)));
  SkeletonizeEvent event;
  EXPECT_FALSE(stream->Read(&event));  // no event: the job never started
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("--upload-idle-timeout"));
  WaitMemoryFree();
}

TEST_F(UploadLimitsTest, APeerMayHaveOnlySoManyUploadsInProgress) {
  ServerOptions options;
  options.max_uploads_per_peer = 2;
  options.skeletonize = gate_.Fn();  // counts the jobs that run
  StartServer(options);
  auto first = Stall(OptionsMessage(0, false, 1000));
  auto second = Stall(OptionsMessage(0, false, 1000));
  WaitMemoryUsed(2 * 12 * 1000);  // both uploads are under way

  // A third from the same address (127.0.0.1, another port) is refused at
  // once, before its upload is read.
  const CallResult refused = Call(Messages(small_, 500, OptionsMessage()));
  EXPECT_EQ(refused.status.error_code(), grpc::RESOURCE_EXHAUSTED)
      << refused.status.error_message();
  EXPECT_THAT(refused.status.error_message(), HasSubstr("--max-uploads-per-peer=2"));
  EXPECT_EQ(gate_.Jobs(), 0);  // the refused job never ran

  // Once one of them has ended, a new one is let in.
  first->ctx.TryCancel();
  EXPECT_EQ(first->Finish().error_code(), grpc::CANCELLED);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (true) {
    const CallResult r = Call(Messages(small_, 500, OptionsMessage()));
    if (r.status.ok()) break;
    // The cancelled upload's slot is given back when its call ends, just
    // after the client hears of it: bounded retry.
    ASSERT_EQ(r.status.error_code(), grpc::RESOURCE_EXHAUSTED) << r.status.error_message();
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the slot was never given back";
  }
  second->ctx.TryCancel();
  second->Finish();
}

TEST_F(UploadLimitsTest, AJobThatCanNeverFitIsRefusedAtOnceAndOneThatCannotFitNowIsToldToRetry) {
  ServerOptions options;
  options.memory_budget_bytes = 12 * 1000;
  StartServer(options);
  const std::vector<float> big = Scan(synthetic::Shape::kTube, 1500, 2);
  // Announced or streamed, 1500 points need 18000 bytes of a 12000-byte
  // budget: no retry can help.
  for (const CallResult& r : {Call(Messages(big, 100, OptionsMessage(0, false, 1500))),
                              Call(Messages(big, 100, OptionsMessage()))}) {
    EXPECT_EQ(r.status.error_code(), grpc::INVALID_ARGUMENT) << r.status.error_message();
    EXPECT_THAT(r.status.error_message(), HasSubstr("--memory-budget-bytes=12000"));
    EXPECT_THAT(r.status.error_message(), HasSubstr("never"));
    EXPECT_THAT(r.status.error_message(), Not(HasSubstr("retry")));
  }
  // 900 points fit the budget, but not while another upload holds 600.
  auto holder = Stall(OptionsMessage(0, false, 600));
  WaitMemoryUsed(12 * 600);
  const std::vector<float> fits = Scan(synthetic::Shape::kTube, 900, 2);
  CallResult r = Call(Messages(fits, 100, OptionsMessage(0, false, 900)));
  EXPECT_EQ(r.status.error_code(), grpc::RESOURCE_EXHAUSTED) << r.status.error_message();
  EXPECT_THAT(r.status.error_message(), HasSubstr("retry later"));
  holder->ctx.TryCancel();
  holder->Finish();
  WaitMemoryFree();
  r = Call(Messages(fits, 100, OptionsMessage(0, false, 900)));
  EXPECT_TRUE(r.status.ok()) << r.status.error_message();
}

}  // namespace
}  // namespace ogskel::server
