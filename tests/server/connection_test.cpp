// The server's listening socket and its connections: one port per server
// (no SO_REUSEPORT), addresses checked before anything binds, idle
// connections closed after --connection-idle-timeout, and connections closed
// after --max-connection-age while their calls still finish. In-process
// servers on port 0; waits are on the channel's state or a socket read,
// bounded by a deadline, never a sleep.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "service_fixture.h"

namespace ogskel::server {
namespace {

using ::testing::HasSubstr;
using namespace testing_fixture;  // NOLINT: the fixture's helpers

class ConnectionTest : public ServerTest {
 protected:
  // Connected makes a channel of its own and waits until it is READY.
  std::shared_ptr<grpc::Channel> Connected() {
    auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                                       grpc::InsecureChannelCredentials());
    EXPECT_TRUE(channel->WaitForConnected(std::chrono::system_clock::now() +
                                          std::chrono::seconds(30)));
    return channel;
  }
};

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

TEST_F(ConnectionTest, AConnectionWithoutCallsIsClosedAfterTheIdleTimeout) {
  ServerOptions options;
  options.connection_idle_timeout = std::chrono::milliseconds(500);
  StartServer(options);
  // An HTTP/2 connection that made a call and then nothing: the server says
  // GOAWAY, the channel leaves READY (and reconnects for its next call).
  auto channel = Connected();
  ASSERT_EQ(channel->GetState(false), GRPC_CHANNEL_READY);
  EXPECT_TRUE(channel->WaitForStateChange(GRPC_CHANNEL_READY, std::chrono::system_clock::now() +
                                                                  std::chrono::seconds(30)))
      << "the idle connection stayed open";
  // A TCP connection that never says anything: closed too.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  timeval timeout{30, 0};  // a bound, not an expectation
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(server_->port()));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  char buf[256];
  ssize_t n;
  while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) {
  }
  const int err = errno;
  ::close(fd);
  EXPECT_TRUE(n == 0 || (err != EAGAIN && err != EWOULDBLOCK))
      << "the silent connection stayed open";
  ExpectServing();
}

TEST_F(ConnectionTest, AConnectionPastItsMaximumAgeIsClosedAndItsCallStillFinishes) {
  ServerOptions options;
  options.max_connection_age = std::chrono::seconds(1);
  options.max_connection_age_grace = std::chrono::seconds(120);
  options.workers = 1;
  options.skeletonize = gate_.Fn();
  StartServer(options);
  gate_.block = 1;
  auto channel = Connected();
  auto stub = v1::Skeletonizer::NewStub(channel);
  // A call on the connection until the gate holds its job. One that the
  // connection's GOAWAY overtakes before the server took it (a slow run:
  // UNAVAILABLE, "GOAWAY received", as a client's retry would see it) is made
  // again, on the channel's next connection.
  std::future<CallResult> running;
  for (int attempt = 0;; ++attempt) {
    ASSERT_LT(attempt, 10) << "no call got to run before its connection aged";
    std::promise<void> ended;
    std::future<void> ended_signal = ended.get_future();
    running = std::async(std::launch::async, [&, ended = std::move(ended)]() mutable {
      grpc::ClientContext ctx;
      SetDeadline(&ctx, std::chrono::seconds(120));
      CallResult r;
      auto writer = stub->Skeletonize(&ctx, &r.response);
      for (const auto& m : Messages(small_, 500, OptionsMessage())) writer->Write(m);
      writer->WritesDone();
      r.status = writer->Finish();
      ended.set_value();
      return r;
    });
    // Either the gate holds the job or the call ended without it.
    {
      std::unique_lock<std::mutex> lock(gate_.mu);
      while (gate_.started == 0 &&
             ended_signal.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
        gate_.cv.wait_for(lock, std::chrono::milliseconds(5));  // two signals: poll both
      }
      if (gate_.started > 0) break;
    }
    const CallResult r = running.get();
    ASSERT_EQ(r.status.error_code(), grpc::UNAVAILABLE) << r.status.error_message();
  }
  // The connection reaches its age while the job runs: GOAWAY, so the
  // channel is no longer READY for new calls...
  EXPECT_TRUE(channel->WaitForStateChange(GRPC_CHANNEL_READY, std::chrono::system_clock::now() +
                                                                  std::chrono::seconds(30)))
      << "the connection outlived --max-connection-age";
  // ... but the call on it gets the grace period to finish.
  gate_.Release();
  const CallResult r = running.get();
  EXPECT_TRUE(r.status.ok()) << r.status.error_message();
}

}  // namespace
}  // namespace ogskel::server
