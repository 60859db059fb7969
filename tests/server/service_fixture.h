// tests/server/service_fixture.h: an in-process ogskel-server on port 0 and
// the raw generated stub, with helpers to build upload streams; shared by the
// end-to-end tests of the service (server_test.cpp, upload_limits_test.cpp,
// connection_test.cpp).
#pragma once

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "grpcpp/grpcpp.h"
#include "ogskel/server/server.h"
#include "ogskel/synthetic/shapes.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "support/gate.h"
#include "support/same_skeleton.h"
#include "support/scan.h"

namespace ogskel::server::testing_fixture {

using v1::SkeletonizeEvent;
using v1::SkeletonizeRequest;
using v1::SkeletonizeResponse;
using testing_support::Gate;
using testing_support::Scan;

inline SkeletonizeRequest OptionsMessage(std::uint32_t k = 0, bool labels = false,
                                  std::uint64_t expected = 0) {
  SkeletonizeRequest r;
  r.mutable_options()->set_max_points_per_leaf(k);
  r.mutable_options()->set_return_labels(labels);
  r.mutable_options()->set_expected_points(expected);
  r.mutable_options()->set_client_job_id("test");
  return r;
}

inline std::vector<SkeletonizeRequest> Messages(const std::vector<float>& xyz, std::size_t chunk_points,
                                         const SkeletonizeRequest& options) {
  std::vector<SkeletonizeRequest> out{options};
  const std::size_t n = xyz.size() / 3;
  for (std::size_t i = 0; i < n; i += chunk_points) {
    SkeletonizeRequest r;
    v1::EncodePoints(xyz.data() + 3 * i, std::min(chunk_points, n - i), r.mutable_points());
    out.push_back(std::move(r));
  }
  return out;
}

struct CallResult {
  grpc::Status status;
  SkeletonizeResponse response;
};

class ServerTest : public ::testing::Test {
 protected:
  // OGSKEL_TEST_LOG_LEVEL / OGSKEL_TEST_LOG_FORMAT show the server's log.
  static void SetUpTestSuite() {
    const char* level = std::getenv("OGSKEL_TEST_LOG_LEVEL");
    const char* format = std::getenv("OGSKEL_TEST_LOG_FORMAT");
    ASSERT_TRUE(ConfigureLogging(level ? level : "off", format ? format : "text").ok());
  }

  void StartServer(ServerOptions options = {}) {
    options.address = "127.0.0.1:0";
    if (options.workers == 0) options.workers = 2;
    auto server = Server::Start(options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    ASSERT_GT(server_->port(), 0);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::Skeletonizer::NewStub(channel_);
  }

  void TearDown() override {
    gate_.Release();
    if (server_) server_->Shutdown(std::chrono::seconds(10));
  }

  static void SetDeadline(grpc::ClientContext* ctx, std::chrono::milliseconds d) {
    ctx->set_deadline(std::chrono::system_clock::now() + d);
  }

  CallResult Call(const std::vector<SkeletonizeRequest>& messages, grpc::ClientContext* ctx) {
    CallResult r;
    auto writer = stub_->Skeletonize(ctx, &r.response);
    for (const auto& m : messages) {
      if (!writer->Write(m)) break;
    }
    writer->WritesDone();
    r.status = writer->Finish();
    return r;
  }

  CallResult Call(const std::vector<SkeletonizeRequest>& messages) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, std::chrono::seconds(120));
    return Call(messages, &ctx);
  }

  // ExpectServing checks that a small valid job still succeeds.
  void ExpectServing() {
    const CallResult r = Call(Messages(small_, 500, OptionsMessage()));
    EXPECT_TRUE(r.status.ok()) << r.status.error_message();
    EXPECT_GT(r.response.weights_size(), 0);
  }

  v1::ServerInfo Info() {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, std::chrono::seconds(30));
    v1::ServerInfo info;
    EXPECT_TRUE(stub_->GetServerInfo(&ctx, v1::GetServerInfoRequest(), &info).ok());
    return info;
  }

  // WaitMemoryFree polls (bounded) until no job holds budget: the server
  // releases it asynchronously after a cancelled call.
  void WaitMemoryFree() { WaitMemoryUsed(0); }

  // WaitMemoryUsed polls (bounded) until the jobs hold exactly `bytes` of the
  // budget: a reservation is made when the options arrive, which the client
  // is not told about.
  void WaitMemoryUsed(std::uint64_t bytes) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (Info().memory_used_bytes() != bytes) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline)
          << "memory used stays " << Info().memory_used_bytes() << ", not " << bytes;
      std::this_thread::yield();
    }
  }

  // Stalled is an upload that sent its options and then nothing: the call
  // stays open until the server ends it (or the test's deadline).
  struct Stalled {
    grpc::ClientContext ctx;
    SkeletonizeResponse response;
    std::unique_ptr<grpc::ClientWriter<SkeletonizeRequest>> writer;
    // Finish waits for the server's answer.
    grpc::Status Finish() { return writer->Finish(); }
  };
  std::unique_ptr<Stalled> Stall(const SkeletonizeRequest& options,
                                 std::chrono::seconds deadline = std::chrono::seconds(120)) {
    auto s = std::make_unique<Stalled>();
    SetDeadline(&s->ctx, deadline);
    s->writer = stub_->Skeletonize(&s->ctx, &s->response);
    EXPECT_TRUE(s->writer->Write(options));
    return s;
  }

  Gate gate_;
  std::unique_ptr<Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Skeletonizer::Stub> stub_;
  const std::vector<float> small_ = Scan(synthetic::Shape::kTube, 2000, 7);
};

using testing_support::ExpectSameSkeleton;

inline Skeleton FromResponse(const SkeletonizeResponse& r) {
  absl::StatusOr<Skeleton> s = v1::FromProto(r);
  EXPECT_TRUE(s.ok()) << s.status();
  return s.ok() ? *s : Skeleton{};
}

inline SkeletonizeRequest PointsMessage(std::vector<float> xyz) {
  SkeletonizeRequest r;
  r.set_points(std::string(reinterpret_cast<const char*>(xyz.data()), xyz.size() * sizeof(float)));
  return r;
}

}  // namespace ogskel::server::testing_fixture
