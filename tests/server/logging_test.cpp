// The server's log: the rate limit of repeated warnings (LogLimiter, on a
// clock the test moves) and gRPC's own log lines, which must come out in the
// server's format (--log-format json: one object per line).
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "grpcpp/grpcpp.h"
#include "log_limiter.h"
#include "ogskel/server/server.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "support/json_log.h"
#include "support/stderr_capture.h"
#include "support/test_certs.h"

namespace ogskel::server {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Pair;
using testing_support::JsonField;
using testing_support::JsonLogLines;

class FakeClock {
 public:
  LogLimiter::Clock::time_point now = LogLimiter::Clock::time_point{} + std::chrono::hours(1);
  std::function<LogLimiter::Clock::time_point()> Fn() {
    return [this] { return now; };
  }
};

TEST(LogLimiter, LetsABurstThroughPerWindowAndCountsTheRest) {
  FakeClock clock;
  LogLimiter limiter(3, std::chrono::seconds(10), clock.Fn());
  std::uint64_t suppressed = 99;
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(limiter.Admit("auth missing", &suppressed)) << i;
    EXPECT_EQ(suppressed, 0u);
  }
  for (int i = 0; i < 7; ++i) EXPECT_FALSE(limiter.Admit("auth missing", &suppressed)) << i;
  // Another kind has its own budget.
  EXPECT_TRUE(limiter.Admit("auth invalid", &suppressed));
  EXPECT_EQ(suppressed, 0u);
  // Still the same window: held back.
  clock.now += std::chrono::seconds(9);
  EXPECT_FALSE(limiter.Admit("auth missing", &suppressed));
  // The next window: the first line carries the count of the held back.
  clock.now += std::chrono::seconds(1);
  EXPECT_TRUE(limiter.Admit("auth missing", &suppressed));
  EXPECT_EQ(suppressed, 8u);
  EXPECT_TRUE(limiter.Admit("auth missing", &suppressed));
  EXPECT_EQ(suppressed, 0u);
  EXPECT_TRUE(limiter.Admit("auth missing", &suppressed));
  EXPECT_FALSE(limiter.Admit("auth missing", &suppressed));
  EXPECT_FALSE(limiter.Admit("auth missing", &suppressed));
  // What is still held back when the log ends.
  EXPECT_THAT(limiter.TakeSuppressed(), ElementsAre(Pair("auth missing", 2u)));
  EXPECT_THAT(limiter.TakeSuppressed(), ::testing::IsEmpty());
}

TEST(LogLimiter, ForgetsKindsThatWentQuiet) {
  FakeClock clock;
  LogLimiter limiter(1, std::chrono::seconds(10), clock.Fn());
  std::uint64_t suppressed = 0;
  for (int i = 0; i < 1000; ++i) {
    EXPECT_TRUE(limiter.Admit("kind " + std::to_string(i), &suppressed));
  }
  EXPECT_EQ(limiter.kinds(), 1000u);
  clock.now += std::chrono::seconds(20);
  EXPECT_TRUE(limiter.Admit("another", &suppressed));
  EXPECT_EQ(limiter.kinds(), 1u);  // the quiet ones, with nothing held back, are gone
}

TEST(GrpcLog, GrpcsOwnLinesAreWrittenInTheServersFormat) {
  const testing_support::TestCerts* certs = testing_support::TestCerts::Shared();
  ASSERT_NE(certs, nullptr);
  const fs::path file = fs::path(::testing::TempDir()) /
                        ("ogskel_grpc_log_" + std::to_string(::getpid()) + ".log");
  std::string log;
  {
    testing_support::StderrCapture capture(file);
    ASSERT_TRUE(ConfigureLogging("info", "json").ok());
    ServerOptions options;
    options.address = "127.0.0.1:0";
    options.workers = 1;
    options.tls_cert_file = certs->Path("server.pem");
    options.tls_key_file = certs->Path("server.key");
    auto server = Server::Start(options);
    ASSERT_TRUE(server.ok()) << server.status();
    // A plaintext client: the server's TLS handshake fails, which gRPC logs.
    auto stub = v1::Skeletonizer::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string((*server)->port()), grpc::InsecureChannelCredentials()));
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::ServerInfo info;
    EXPECT_EQ(stub->GetServerInfo(&ctx, v1::GetServerInfoRequest(), &info).error_code(),
              grpc::StatusCode::UNAVAILABLE);
    (*server)->Shutdown(std::chrono::seconds(10));
    log = capture.Stop();
  }
  ASSERT_TRUE(ConfigureLogging("off", "text").ok());
  fs::remove(file);
  int lines = 0;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    ++lines;
    EXPECT_TRUE(!line.empty() && line.front() == '{' && line.back() == '}')
        << "not a JSON line: " << line;
  }
  EXPECT_GT(lines, 0);
  bool handshake = false;
  for (const std::string& line : JsonLogLines(log, "grpc")) {
    EXPECT_FALSE(JsonField(line, "file").empty()) << line;
    handshake = handshake || JsonField(line, "message").find("Handshake failed") != std::string::npos;
  }
  EXPECT_TRUE(handshake) << log;
}

}  // namespace
}  // namespace ogskel::server
