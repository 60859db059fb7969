// The server's listening socket: one port per server (no SO_REUSEPORT), and
// addresses checked before anything binds. In-process servers on port 0.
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
using namespace testing_fixture;  // NOLINT: the fixture's helpers

using ConnectionTest = ServerTest;

TEST_F(ConnectionTest, ASecondServerOnTheSamePortFailsToStartNamingThePort) {
  StartServer();
  const std::string address = "127.0.0.1:" + std::to_string(server_->port());
  ServerOptions second;
  second.address = address;
  second.workers = 1;
  absl::StatusOr<std::unique_ptr<Server>> refused = Server::Start(second);
  ASSERT_FALSE(refused.ok()) << "a second server listens on " << address;
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(refused.status().message(), HasSubstr("--address=" + address));
  EXPECT_THAT(refused.status().message(), HasSubstr("in use"));
  ExpectServing();
}

TEST(ListenAddress, MalformedAddressesAreRefusedBeforeAnythingBinds) {
  ASSERT_TRUE(ConfigureLogging("off", "text").ok());
  struct Case {
    const char* address;
    const char* why;
  };
  // gRPC would listen on a port of its choosing for the first, civetweb
  // would read 999 as 231 (mod 256): neither may start.
  const std::vector<Case> cases = {
      {"127.0.0.1:99999", "port"},
      {"127.0.0.1:-1", "port"},
      {"127.0.0.1:80x", "port"},
      {"127.0.0.1:", "port"},
      {"127.0.0.1", "host:port"},
      {"999.1.1.1:80", "999.1.1.1"},
      {"1.2.3:80", "1.2.3"},
      {"[::1:80", "host:port"},
      {"[not-v6]:80", "not-v6"},
      {"bad host:80", "bad host"},
      {":80", "host"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.address);
    ServerOptions grpc_address;
    grpc_address.address = c.address;
    absl::StatusOr<std::unique_ptr<Server>> s = Server::Start(grpc_address);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << s.status();
    EXPECT_THAT(s.status().message(), HasSubstr(std::string("--address=") + c.address));
    EXPECT_THAT(s.status().message(), HasSubstr(c.why));

    ServerOptions metrics_address;
    metrics_address.address = "127.0.0.1:0";
    metrics_address.metrics_address = c.address;
    s = Server::Start(metrics_address);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << s.status();
    EXPECT_THAT(s.status().message(), HasSubstr(std::string("--metrics-address=") + c.address));
  }
  // Host names and the usual forms are fine.
  for (const char* good : {"localhost:0", "0.0.0.0:0", "127.0.0.1:0"}) {
    ServerOptions o;
    o.address = good;
    o.workers = 1;
    absl::StatusOr<std::unique_ptr<Server>> s = Server::Start(o);
    EXPECT_TRUE(s.ok()) << good << ": " << s.status();
  }
}

}  // namespace
}  // namespace ogskel::server
