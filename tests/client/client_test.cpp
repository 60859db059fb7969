// End-to-end tests of ogskel::Client against in-process servers on port 0,
// the real ogskel-server binary (SIGTERM drain) and the CLI's remote mode.
// No sleeping to wait: futures, condition variables, and bounded polling
// only where nothing gives a signal.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/gate.h"
#include "support/run_cli.h"
#include "support/same_skeleton.h"
#include "support/scan.h"
#include "support/server_process.h"
#include "ogskel/client/client.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/server/server.h"
#include "ogskel/synthetic/shapes.h"
#include "grpc/grpc.h"
#include "grpcpp/grpcpp.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"

namespace ogskel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using server::Server;
using server::ServerOptions;
using server::SkeletonizeFn;

using testing_support::Scan;
using testing_support::View;

using testing_support::ExpectSameSkeleton;
using testing_support::Gate;
using testing_support::Slurp;

class ClientTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* level = std::getenv("OGSKEL_TEST_LOG_LEVEL");
    ASSERT_TRUE(server::ConfigureLogging(level ? level : "off", "text").ok());
  }

  std::unique_ptr<Server> StartServer(ServerOptions options, Gate* gate) {
    options.address = "127.0.0.1:0";
    if (options.workers == 0) options.workers = 2;
    if (gate != nullptr) options.skeletonize = gate->Fn();
    auto server = Server::Start(options);
    EXPECT_TRUE(server.ok()) << server.status();
    return server.ok() ? std::move(*server) : nullptr;
  }

  void Start(ServerOptions options = {}, ClientOptions client_options = {}) {
    server_ = StartServer(std::move(options), &gate_);
    ASSERT_TRUE(server_);
    auto client = Client::Create("127.0.0.1:" + std::to_string(server_->port()), client_options);
    ASSERT_TRUE(client.ok()) << client.status();
    client_ = std::move(*client);
  }

  void TearDown() override {
    gate_.Release();
    client_.reset();
    if (server_) server_->Shutdown(std::chrono::seconds(10));
  }

  void WaitMemoryFree() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (true) {
      auto info = client_->GetServerInfo();
      ASSERT_TRUE(info.ok()) << info.status();
      if (info->memory_used_bytes == 0 && info->running == 0) return;
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the server never freed the job";
      std::this_thread::yield();
    }
  }

  void ExpectServing() {
    auto r = client_->Skeletonize(View(small_), {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_GT(r->nodes.size(), 0u);
  }

  // HoldTheOnlyWorker starts a server with one worker and no queue, runs
  // `warm_up` quick jobs (so the server has run times for its retry hint;
  // without any it hints 2 s), then holds the worker with a job until gate_
  // is released: meanwhile every other job is refused (RESOURCE_EXHAUSTED).
  // Returns the held job.
  std::future<absl::StatusOr<Skeleton>> HoldTheOnlyWorker(int warm_up) {
    ServerOptions options;
    options.workers = 1;
    options.queue_depth = 0;
    Start(options);
    for (int i = 0; i < warm_up; ++i) EXPECT_TRUE(client_->Skeletonize(View(small_), {}).ok());
    gate_.block = 1;
    auto held = client_->SkeletonizeAsync(View(small_), {});
    gate_.WaitStarted(1);
    return held;
  }

  Gate gate_;
  std::unique_ptr<Server> server_;
  std::unique_ptr<Client> client_;
  const std::vector<float> small_ = Scan(synthetic::Shape::kTube, 2000, 7);
};

// Destroying the last Client leaves gRPC initialised, so that it does not run
// grpc_shutdown, which joins gRPC's executor threads and could wait up to 10 s
// for one of them (client.cpp). ctest runs each test in a process of its own:
// nothing else holds gRPC here.
TEST(ClientLifetime, TheLastClientDoesNotShutGrpcDown) {
  EXPECT_EQ(grpc_is_initialized(), 0);
  {
    auto client = Client::Create("127.0.0.1:1");
    ASSERT_TRUE(client.ok());
    EXPECT_NE(grpc_is_initialized(), 0);
  }
  EXPECT_NE(grpc_is_initialized(), 0);
}

TEST_F(ClientTest, CreateAndCallsRejectBadOptions) {
  EXPECT_EQ(Client::Create("").status().code(), absl::StatusCode::kInvalidArgument);
  auto client = Client::Create("127.0.0.1:1");
  ASSERT_TRUE(client.ok());
  for (auto set : std::vector<std::function<void(RetryPolicy&)>>{
           [](RetryPolicy& p) { p.max_attempts = -1; }, [](RetryPolicy& p) { p.jitter = 2; },
           [](RetryPolicy& p) { p.backoff_multiplier = 0.5; },
           [](RetryPolicy& p) { p.max_backoff = std::chrono::milliseconds(-1); }}) {
    CallOptions call;
    set(call.retry);
    auto r = (*client)->Skeletonize(View(small_), {}, call);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
    EXPECT_THAT(std::string(r.status().message()), HasSubstr("retry"));
  }
}

TEST_F(ClientTest, ResultEqualsInProcess) {
  Start();
  const std::vector<float> xyz = Scan(synthetic::Shape::kTree, 20000, 3);
  for (bool raw : {false, true}) {
    SkeletonizeOptions options;
    options.compute_labels = true;
    options.raw = raw;
    auto local = skeletonize(View(xyz), options);
    ASSERT_TRUE(local.ok()) << local.status();
    auto remote = client_->Skeletonize(View(xyz), options);
    ASSERT_TRUE(remote.ok()) << remote.status();
    ExpectSameSkeleton(*remote, *local);
  }
}

TEST_F(ClientTest, ChunkSizesGiveIdenticalResults) {
  Start();
  const std::vector<float> xyz = Scan(synthetic::Shape::kY, 3000, 5);
  auto local = skeletonize(View(xyz), {});
  ASSERT_TRUE(local.ok());
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{1000}, xyz.size() / 3,
                            std::size_t{1} << 20}) {
    CallOptions call;
    call.chunk_points = chunk;
    auto remote = client_->Skeletonize(View(xyz), {}, call);
    ASSERT_TRUE(remote.ok()) << "chunk " << chunk << ": " << remote.status();
    ExpectSameSkeleton(*remote, *local);
  }
}

TEST_F(ClientTest, AsyncFormsGiveTheResult) {
  Start();
  auto local = skeletonize(View(small_), {});
  ASSERT_TRUE(local.ok());
  std::future<absl::StatusOr<Skeleton>> f1 = client_->SkeletonizeAsync(View(small_), {});
  std::promise<absl::StatusOr<Skeleton>> p;
  client_->SkeletonizeAsync(View(small_), {}, {},
                            [&p](absl::StatusOr<Skeleton> r) { p.set_value(std::move(r)); });
  auto r1 = f1.get();
  auto r2 = p.get_future().get();
  ASSERT_TRUE(r1.ok()) << r1.status();
  ASSERT_TRUE(r2.ok()) << r2.status();
  ExpectSameSkeleton(*r1, *local);
  ExpectSameSkeleton(*r2, *local);
}

TEST_F(ClientTest, InvalidInputIsInvalidArgumentWithoutRetry) {
  Start();
  std::vector<float> bad = small_;
  bad[3 * 10 + 1] = std::numeric_limits<float>::quiet_NaN();
  int retries = 0;
  CallOptions call;
  call.on_retry = [&](const absl::Status&, int, std::chrono::milliseconds) { ++retries; };
  auto r = client_->Skeletonize(View(bad), {}, call);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("10"));
  EXPECT_EQ(retries, 0);
  SkeletonizeOptions o;
  o.reeb.slab_width = -1;  // validated before anything is sent
  EXPECT_EQ(client_->Skeletonize(View(small_), o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(ClientTest, ProgressCallbackReceivesEvents) {
  Start();
  const std::vector<float> xyz = Scan(synthetic::Shape::kTree, 20000, 4);
  std::mutex mu;
  int accepted = 0;
  std::string job_id;
  std::vector<std::pair<Phase, double>> progress;
  CallOptions call;
  call.on_accepted = [&](std::uint32_t, const std::string& id) {
    std::lock_guard<std::mutex> lock(mu);
    ++accepted;
    job_id = id;
  };
  call.on_progress = [&](Phase phase, double fraction) {
    std::lock_guard<std::mutex> lock(mu);
    progress.emplace_back(phase, fraction);
  };
  auto r = client_->Skeletonize(View(xyz), {}, call);
  ASSERT_TRUE(r.ok()) << r.status();
  std::lock_guard<std::mutex> lock(mu);
  EXPECT_EQ(accepted, 1);
  EXPECT_THAT(job_id, HasSubstr("job-"));
  for (std::size_t i = 1; i < progress.size(); ++i) {
    EXPECT_GE(static_cast<int>(progress[i].first), static_cast<int>(progress[i - 1].first));
    if (progress[i].first == progress[i - 1].first) {
      EXPECT_GE(progress[i].second, progress[i - 1].second);
    }
  }
  for (const auto& [phase, fraction] : progress) {
    EXPECT_GE(fraction, 0.0);
    EXPECT_LE(fraction, 1.0);
  }
}

TEST_F(ClientTest, CancelMidUploadEndsTheCallAndTheServerServesOn) {
  ServerOptions options;
  options.workers = 1;
  Start(options);
  const std::vector<float> big = Scan(synthetic::Shape::kTube, 200000, 2);
  CancelToken token;
  CallOptions call;
  call.chunk_points = 1;  // 200k messages: the upload takes a while
  call.cancel = &token;
  auto f = client_->SkeletonizeAsync(View(big), {}, call);
  // The server reserves the announced cloud when the options arrive.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (true) {
    auto info = client_->GetServerInfo();
    ASSERT_TRUE(info.ok());
    if (info->memory_used_bytes > 0) break;
    ASSERT_LT(std::chrono::steady_clock::now(), deadline);
    std::this_thread::yield();
  }
  token.Cancel();
  EXPECT_EQ(f.get().status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(gate_.Jobs(), 0);  // never computed
  WaitMemoryFree();
  ExpectServing();
  // A cancelled token cancels later calls at once.
  EXPECT_EQ(client_->Skeletonize(View(small_), {}, call).status().code(),
            absl::StatusCode::kCancelled);
}

TEST_F(ClientTest, CancelMidComputeFreesTheWorkerForTheNextJob) {
  ServerOptions options;
  options.workers = 1;
  options.queue_depth = 0;
  Start(options);
  gate_.block = 1;
  CancelToken token;
  CallOptions call;
  call.cancel = &token;
  auto f = client_->SkeletonizeAsync(View(small_), {}, call);
  gate_.WaitStarted(1);
  token.Cancel();
  EXPECT_EQ(f.get().status().code(), absl::StatusCode::kCancelled);
  // The only worker is free again: the next job is accepted (queue depth 0
  // would refuse it otherwise) and runs.
  WaitMemoryFree();
  CallOptions once;
  once.retry.max_attempts = 1;
  auto r = client_->Skeletonize(View(small_), {}, once);
  EXPECT_TRUE(r.ok()) << r.status();
}

TEST_F(ClientTest, DeadlineExceeded) {
  Start();
  gate_.block = 1;
  CallOptions call;
  call.timeout = std::chrono::milliseconds(300);
  auto r = client_->Skeletonize(View(small_), {}, call);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDeadlineExceeded) << r.status();
  gate_.Release();
  ExpectServing();
}

TEST_F(ClientTest, FullQueueIsResourceExhaustedWithoutRetriesAndSucceedsWithThem) {
  auto held = HoldTheOnlyWorker(0);

  CallOptions once;
  once.retry.max_attempts = 1;
  auto refused = client_->Skeletonize(View(small_), {}, once);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted) << refused.status();

  // With retries: the first attempt is refused; release the worker then, and
  // the retry (after the server's pushback) succeeds.
  std::mutex mu;
  std::vector<std::pair<int, std::chrono::milliseconds>> retries;
  CallOptions retry;
  retry.retry.max_attempts = 5;
  retry.on_retry = [&](const absl::Status& s, int attempt, std::chrono::milliseconds delay) {
    EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
    {
      std::lock_guard<std::mutex> lock(mu);
      retries.emplace_back(attempt, delay);
    }
    gate_.Release();
  };
  auto r = client_->Skeletonize(View(small_), {}, retry);
  EXPECT_TRUE(r.ok()) << r.status();
  std::lock_guard<std::mutex> lock(mu);
  ASSERT_GE(retries.size(), 1u);
  EXPECT_EQ(retries[0].first, 1);
  // The server's grpc-retry-pushback-ms replaces the computed backoff: 2000
  // while no job has finished (the server has nothing to estimate from).
  EXPECT_EQ(retries[0].second, std::chrono::milliseconds(2000));
  EXPECT_TRUE(held.get().ok());
}

TEST_F(ClientTest, PushbackFollowsTheServersRecentJobTimes) {
  // Jobs of a few milliseconds have finished: the server's hint is their
  // mean run time per admitted job and worker, at least 50 ms, and well
  // below both its no-history 2000 ms and this client's own backoff.
  auto held = HoldTheOnlyWorker(3);
  std::mutex mu;
  std::vector<std::chrono::milliseconds> delays;
  CallOptions retry;
  retry.retry.max_attempts = 5;
  retry.retry.initial_backoff = std::chrono::milliseconds(5000);
  retry.retry.max_backoff = std::chrono::milliseconds(5000);
  retry.retry.jitter = 0;
  retry.on_retry = [&](const absl::Status& s, int, std::chrono::milliseconds delay) {
    EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
    {
      std::lock_guard<std::mutex> lock(mu);
      delays.push_back(delay);
    }
    gate_.Release();
  };
  auto r = client_->Skeletonize(View(small_), {}, retry);
  EXPECT_TRUE(r.ok()) << r.status();
  std::lock_guard<std::mutex> lock(mu);
  ASSERT_GE(delays.size(), 1u);
  EXPECT_GE(delays[0], std::chrono::milliseconds(50));
  EXPECT_LT(delays[0], std::chrono::milliseconds(2000));
  EXPECT_TRUE(held.get().ok());
}

TEST_F(ClientTest, RetriesGoOnUntilTheDeadlineWithTheDefaultOptions) {
  // Short jobs have finished, so the server's pushback hint is short.
  auto held = HoldTheOnlyWorker(3);
  // The only worker is held, the queue holds nothing: every attempt is
  // refused until the worker is let go, which happens only after more
  // retries than a fixed count of attempts would make.
  constexpr int kRetriesBeforeRelease = 8;
  std::mutex mu;
  int retries = 0;
  CallOptions call;  // defaults but a long deadline, as the CLI's --timeout
  call.timeout = std::chrono::seconds(300);
  call.on_retry = [&](const absl::Status& s, int, std::chrono::milliseconds) {
    EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
    std::lock_guard<std::mutex> lock(mu);
    if (++retries == kRetriesBeforeRelease) gate_.Release();
  };
  auto r = client_->Skeletonize(View(small_), {}, call);
  EXPECT_TRUE(r.ok()) << r.status();
  {
    std::lock_guard<std::mutex> lock(mu);
    EXPECT_GE(retries, kRetriesBeforeRelease);
  }
  EXPECT_TRUE(held.get().ok());
}

TEST_F(ClientTest, RetriesStopAtTheDeadline) {
  auto held = HoldTheOnlyWorker(0);
  CallOptions call;  // no limit on attempts but the deadline
  // Below the 2 s pushback the server sends while no job has finished.
  call.timeout = std::chrono::milliseconds(1000);
  int retries = 0;
  call.on_retry = [&](const absl::Status&, int, std::chrono::milliseconds) { ++retries; };
  auto r = client_->Skeletonize(View(small_), {}, call);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted) << r.status();
  EXPECT_EQ(retries, 0);
  gate_.Release();
  EXPECT_TRUE(held.get().ok());
}

// ClosedPort is a loopback port nothing listens on (bound, then closed):
// every attempt to it is UNAVAILABLE.
int ClosedPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

TEST_F(ClientTest, UnavailableIsRetriedWithBackoff) {
  auto client = Client::Create("127.0.0.1:" + std::to_string(ClosedPort()));
  ASSERT_TRUE(client.ok());
  std::vector<int> attempts;
  CallOptions call;
  call.retry.initial_backoff = std::chrono::milliseconds(1);
  call.retry.max_backoff = std::chrono::milliseconds(4);
  call.retry.max_attempts = 3;
  call.on_retry = [&](const absl::Status& s, int attempt, std::chrono::milliseconds delay) {
    EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
    EXPECT_LE(delay, std::chrono::milliseconds(5));
    attempts.push_back(attempt);
  };
  auto r = (*client)->Skeletonize(View(small_), {}, call);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(attempts, (std::vector<int>{1, 2}));
  auto health = (*client)->CheckHealth();
  EXPECT_EQ(health.status().code(), absl::StatusCode::kUnavailable);
}

TEST_F(ClientTest, WithoutALimitOnAttemptsRetriesGoOnAtTheCappedBackoffUntilTheDeadline) {
  auto client = Client::Create("127.0.0.1:" + std::to_string(ClosedPort()));
  ASSERT_TRUE(client.ok());
  std::vector<std::chrono::milliseconds> delays;
  CallOptions call;
  call.timeout = std::chrono::milliseconds(500);
  call.retry.initial_backoff = std::chrono::milliseconds(1);
  call.retry.max_backoff = std::chrono::milliseconds(8);  // reached at the 4th retry
  call.on_retry = [&](const absl::Status&, int, std::chrono::milliseconds delay) {
    delays.push_back(delay);
  };
  auto r = (*client)->Skeletonize(View(small_), {}, call);
  // The last attempt's error when no time was left for another, or the
  // deadline itself when it cut an attempt short (on a loaded machine an
  // attempt at a closed port can take long enough); never a success or
  // another error.
  EXPECT_TRUE(r.status().code() == absl::StatusCode::kUnavailable ||
              r.status().code() == absl::StatusCode::kDeadlineExceeded)
      << r.status();
  // Far more than a count of 5, each within the cap (and its jitter).
  EXPECT_GT(delays.size(), 10u);
  for (std::chrono::milliseconds d : delays) EXPECT_LE(d, std::chrono::milliseconds(10));
}

TEST_F(ClientTest, SixteenConcurrentThreadsGetCorrectResults) {
  ServerOptions options;
  options.workers = 2;
  options.queue_depth = 32;
  Start(options);
  std::vector<std::vector<float>> clouds;
  std::vector<Skeleton> expected;
  for (int i = 0; i < 4; ++i) {
    clouds.push_back(Scan(static_cast<synthetic::Shape>(i % 4), 3000, 10 + i));
    auto local = skeletonize(View(clouds.back()), {});
    ASSERT_TRUE(local.ok());
    expected.push_back(*local);
  }
  std::vector<absl::StatusOr<Skeleton>> results(16, absl::UnknownError("not run"));
  std::vector<std::thread> threads;
  for (int t = 0; t < 16; ++t) {
    threads.emplace_back([&, t] {
      CallOptions call;
      call.chunk_points = 100 + 37 * t;
      results[t] = client_->Skeletonize(View(clouds[t % 4]), {}, call);
    });
  }
  for (auto& t : threads) t.join();
  for (int t = 0; t < 16; ++t) {
    ASSERT_TRUE(results[t].ok()) << t << ": " << results[t].status();
    ExpectSameSkeleton(*results[t], expected[t % 4]);
  }
}

TEST_F(ClientTest, ServerInfoAndHealth) {
  ServerOptions options;
  options.workers = 3;
  options.queue_depth = 5;
  options.max_points = 123456;
  Start(options);
  auto info = client_->GetServerInfo();
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->version, server::Version());
  EXPECT_EQ(info->workers, 3u);
  EXPECT_EQ(info->queue_depth, 5u);
  EXPECT_EQ(info->max_points, 123456u);
  auto health = client_->CheckHealth();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, HealthStatus::kServing);
  health = client_->CheckHealth("ogskel.v1.Skeletonizer");
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, HealthStatus::kServing);
  health = client_->CheckHealth("no.such.Service");
  ASSERT_TRUE(health.ok());
  EXPECT_EQ(*health, HealthStatus::kServiceUnknown);
}

TEST_F(ClientTest, DnsTargetWorks) {
  Start();
  auto client = Client::Create("dns:///localhost:" + std::to_string(server_->port()));
  ASSERT_TRUE(client.ok()) << client.status();
  auto local = skeletonize(View(small_), {});
  ASSERT_TRUE(local.ok());
  auto r = (*client)->Skeletonize(View(small_), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectSameSkeleton(*r, *local);
}

TEST_F(ClientTest, ExplicitDeadlineInThePastFailsAtOnce) {
  Start();
  CallOptions call;
  call.deadline = std::chrono::system_clock::now() - std::chrono::seconds(1);
  EXPECT_EQ(client_->Skeletonize(View(small_), {}, call).status().code(),
            absl::StatusCode::kDeadlineExceeded);
}

TEST_F(ClientTest, Ipv4ListRoundRobinsOverTwoServers) {
  Gate gate_a, gate_b;
  auto a = StartServer({}, &gate_a);
  auto b = StartServer({}, &gate_b);
  ASSERT_TRUE(a && b);
  auto client = Client::Create("ipv4:127.0.0.1:" + std::to_string(a->port()) + ",127.0.0.1:" +
                               std::to_string(b->port()));
  ASSERT_TRUE(client.ok()) << client.status();
  // round_robin picks among connected servers: the first calls may all go to
  // the one that connected first. Bounded: both must be used within 40 calls.
  int calls = 0;
  while (gate_a.Jobs() == 0 || gate_b.Jobs() == 0) {
    ASSERT_LT(calls, 40) << "a: " << gate_a.Jobs() << ", b: " << gate_b.Jobs();
    auto r = (*client)->Skeletonize(View(small_), {});
    ASSERT_TRUE(r.ok()) << r.status();
    ++calls;
  }
  // Once both are connected, calls alternate.
  const int a0 = gate_a.Jobs(), b0 = gate_b.Jobs();
  for (int i = 0; i < 6; ++i) ASSERT_TRUE((*client)->Skeletonize(View(small_), {}).ok());
  EXPECT_EQ(gate_a.Jobs() - a0, 3);
  EXPECT_EQ(gate_b.Jobs() - b0, 3);
  client->reset();
  a->Shutdown(std::chrono::seconds(5));
  b->Shutdown(std::chrono::seconds(5));
}

// ---- subprocesses: the real server binary and the CLI ----------------------

using testing_support::ServerProcess;

TEST(ServerBinary, SigtermDrainsAnAcceptedJobAndExitsZero) {
  ServerProcess server({"--workers=1", "--drain-seconds=120"});
  ASSERT_TRUE(server.WaitStarted()) << server.Log();
  auto client = Client::Create(server.address());
  ASSERT_TRUE(client.ok());
  ASSERT_TRUE(server.WaitServing(client->get()));
  const std::vector<float> xyz = Scan(synthetic::Shape::kTree, 200000, 9);
  std::promise<void> accepted;
  CallOptions call;
  call.retry.max_attempts = 1;
  call.timeout = std::chrono::seconds(300);
  call.on_accepted = [&](std::uint32_t, const std::string&) { accepted.set_value(); };
  auto f = (*client)->SkeletonizeAsync(View(xyz), {}, call);
  accepted.get_future().wait();
  const int code = server.Terminate();  // returns once the server has drained
  auto r = f.get();
  ASSERT_TRUE(r.ok()) << r.status();
  auto local = skeletonize(View(xyz), {});
  ASSERT_TRUE(local.ok());
  ExpectSameSkeleton(*r, *local);
  EXPECT_EQ(code, 0);
}

TEST(ServerBinary, ClientDestroyedRightAfterItsCallsIsSafe) {
  // With the server in another process, a client's channel is the only user
  // of gRPC's shared callback threads: destroying the client must release
  // the channel on this thread, not leave its last reference to an attempt
  // finishing on a gRPC thread (which made gRPC 1.51 free its completion
  // queue twice). Each round makes a fresh client.
  ServerProcess server({"--workers=2"});
  ASSERT_TRUE(server.WaitStarted()) << server.Log();
  const std::vector<float> xyz = Scan(synthetic::Shape::kTube, 500, 3);
  for (int round = 0; round < 300; ++round) {
    auto client = Client::Create(server.address());
    ASSERT_TRUE(client.ok()) << client.status();
    CallOptions call;
    call.timeout = std::chrono::seconds(60);
    std::vector<std::future<absl::StatusOr<Skeleton>>> calls;
    for (int i = 0; i < 3; ++i) calls.push_back((*client)->SkeletonizeAsync(View(xyz), {}, call));
    for (auto& f : calls) {
      auto r = f.get();
      ASSERT_TRUE(r.ok()) << "round " << round << ": " << r.status()
                          << (server.Alive() ? "" : "\nthe server exited:\n" + server.Log());
    }
    client->reset();
  }
  EXPECT_TRUE(server.Alive());
}

TEST(ServerBinary, ARealJobBesideFiveStalledUploadsSucceedsWithTheClisDefaults) {
  // Five uploads announce 17895697 points each (5 x 214.7 MB: the whole
  // default 1 GiB budget) and then send nothing. The server's idle timeout
  // (2 s here, to keep the test short) ends them; the CLI, with its default
  // options, keeps retrying the refused job until then.
  ServerProcess server({"--workers=1", "--upload-idle-timeout=2"});
  ASSERT_TRUE(server.WaitStarted()) << server.Log();
  auto client = Client::Create(server.address());
  ASSERT_TRUE(client.ok());
  ASSERT_TRUE(server.WaitServing(client->get()));
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::Skeletonizer::NewStub(channel);
  constexpr std::uint64_t kAnnounced = 17895697;
  struct Stalled {
    grpc::ClientContext ctx;
    v1::SkeletonizeResponse response;
    std::unique_ptr<grpc::ClientWriter<v1::SkeletonizeRequest>> writer;
  };
  std::vector<std::unique_ptr<Stalled>> stalled;
  for (int i = 0; i < 5; ++i) {
    auto s = std::make_unique<Stalled>();
    s->ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    s->writer = stub->Skeletonize(&s->ctx, &s->response);
    v1::SkeletonizeRequest options;
    options.mutable_options()->set_expected_points(kAnnounced);
    ASSERT_TRUE(s->writer->Write(options));
    stalled.push_back(std::move(s));
  }
  // The budget is all taken (bounded wait: the client is not told).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (true) {
    auto info = (*client)->GetServerInfo();
    ASSERT_TRUE(info.ok()) << info.status();
    if (info->memory_used_bytes == 5 * 12 * kAnnounced) break;
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << info->memory_used_bytes;
    std::this_thread::yield();
  }

  const fs::path dir = fs::path(::testing::TempDir()) / "ogskel_cli_beside_stalled";
  fs::remove_all(dir);
  fs::create_directories(dir);
  ASSERT_EQ(testing_support::RunCli(dir, "generate tube -o x.ply --points 5000").code, 0);
  const auto local = testing_support::RunCli(dir, "skeletonize x.ply -o local.obj");
  ASSERT_EQ(local.code, 0) << local.err;
  const auto remote =
      testing_support::RunCli(dir, "skeletonize x.ply -o remote.obj --server " + server.address());
  EXPECT_EQ(remote.code, 0) << remote.err;
  EXPECT_FALSE(Slurp(dir / "local.obj").empty());
  EXPECT_TRUE(Slurp(dir / "local.obj") == Slurp(dir / "remote.obj")) << "the results differ";
  for (auto& s : stalled) {
    const grpc::Status status = s->writer->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  }
  EXPECT_TRUE(server.Alive());
  fs::remove_all(dir);
}

TEST(ServerBinary, AFifoAsTokenFileIsRefusedAtOnceInsteadOfHangingTheStart) {
  const fs::path dir = fs::path(::testing::TempDir()) / "ogskel_fifo_token";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string fifo = (dir / "token").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ServerProcess server({"--auth-token-file=" + fifo});
  // Without a writer the FIFO blocks an open() for reading, and the server
  // ignored SIGTERM while it waited: it must refuse it and exit instead.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (server.Alive() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // polling a child: no signal
  }
  const bool exited = !server.Alive();
  if (!exited) {
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  }
  EXPECT_TRUE(exited) << "the server hung reading " << fifo;
  EXPECT_THAT(server.Log(), HasSubstr("--auth-token-file " + fifo + ": not a regular file"));
  fs::remove_all(dir);
}

TEST(ServerBinary, ConnectionsPastASoftFileLimitDoNotStopItAccepting) {
  // gRPC 1.51 stops accepting connections for good once accept() fails for
  // want of a file descriptor (EMFILE), so the server lifts its soft limit to
  // the hard one. Started here with a soft limit of 64 and 200 connections.
  rlimit files{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &files), 0);
  if (files.rlim_max < 1024) GTEST_SKIP() << "hard limit on open files " << files.rlim_max;
  ServerProcess server({"--workers=1"}, 64);
  ASSERT_TRUE(server.WaitStarted()) << server.Log();
  const std::vector<std::string> start = server.LogLines("start");
  ASSERT_EQ(start.size(), 1u);
  EXPECT_GT(std::atoll(testing_support::JsonField(start[0], "max_open_files").c_str()), 64);
  std::vector<int> fds;
  for (int i = 0; i < 200; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(server.port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    fds.push_back(fd);
  }
  // Until the server has taken them all (its open files say so), bounded.
  const std::string fd_dir = "/proc/" + std::to_string(server.pid()) + "/fd";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  auto open_files = [&] {
    std::error_code ec;
    return std::distance(fs::directory_iterator(fd_dir, ec), fs::directory_iterator());
  };
  while (open_files() < 200 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling /proc: no signal
  }
  for (int fd : fds) ::close(fd);
  auto client = Client::Create(server.address());
  ASSERT_TRUE(client.ok());
  CallOptions call;
  call.timeout = std::chrono::seconds(10);
  auto health = (*client)->CheckHealth("", call);
  ASSERT_TRUE(health.ok()) << health.status() << "\n" << server.Log();
  EXPECT_EQ(*health, HealthStatus::kServing);
}

class CliRemote : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("ogskel_cli_remote_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_TRUE(server::ConfigureLogging("off", "text").ok());
    ServerOptions options;
    options.address = "127.0.0.1:0";
    options.workers = 2;
    auto s = Server::Start(options);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(*s);
    address_ = "127.0.0.1:" + std::to_string(server_->port());
  }
  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::seconds(10));
    if (!HasFailure()) fs::remove_all(dir_);
  }
  using Result = testing_support::CliResult;
  Result Run(const std::string& args) { return testing_support::RunCli(dir_, args); }
  // Summary without the timing: "x.ply: N points -> ..., 0.12 s -> out".
  static std::string WithoutTime(const std::string& line) {
    const auto s = line.find(" s -> ");
    const auto c = line.rfind(", ", s);
    return line.substr(0, c) + line.substr(s + 2);
  }
  fs::path dir_;
  std::unique_ptr<Server> server_;
  std::string address_;
};

TEST_F(CliRemote, SkeletonizeRemoteEqualsLocal) {
  ASSERT_EQ(Run("generate tree -o x.ply --points 20000").code, 0);
  ASSERT_EQ(Run("generate ring -o y.ply --points 8000").code, 0);
  Result local = Run("skeletonize x.ply -o local.obj --labels local.txt");
  ASSERT_EQ(local.code, 0) << local.err;
  Result remote = Run("skeletonize x.ply -o remote.obj --labels remote.txt --server " + address_);
  ASSERT_EQ(remote.code, 0) << remote.err;
  EXPECT_EQ(Slurp(dir_ / "local.obj"), Slurp(dir_ / "remote.obj"));
  EXPECT_EQ(Slurp(dir_ / "local.txt"), Slurp(dir_ / "remote.txt"));
  std::string expected = WithoutTime(local.err);
  expected.replace(expected.find("local.obj"), 9, "remote.obj");
  EXPECT_EQ(WithoutTime(remote.err), expected);

  // A batch with two in flight writes the same files as locally.
  ASSERT_EQ(Run("skeletonize x.ply y.ply -o local --format swc").code, 0);
  Result batch = Run("skeletonize x.ply y.ply -o remote --format swc --jobs 2 --timeout 120 "
                     "--server ipv4:" + address_);
  ASSERT_EQ(batch.code, 0) << batch.err;
  for (const char* f : {"x.skeleton.swc", "y.skeleton.swc"}) {
    EXPECT_FALSE(Slurp(dir_ / "local" / f).empty());
    EXPECT_EQ(Slurp(dir_ / "local" / f), Slurp(dir_ / "remote" / f)) << f;
  }
  EXPECT_THAT(batch.err, HasSubstr("x.ply: 20000 points -> "));
  EXPECT_THAT(batch.err, HasSubstr("y.ply: 8000 points -> "));
  EXPECT_LT(batch.err.find("x.ply"), batch.err.find("y.ply"));  // input order

  // --jobs works locally too (issue 10); --timeout is the remote call's.
  Result usage = Run("skeletonize x.ply --timeout 5");
  EXPECT_EQ(usage.code, 2);
  EXPECT_THAT(usage.err, HasSubstr("--server"));
}

TEST_F(CliRemote, RetryFlagsBoundTheAttempts) {
  ASSERT_EQ(Run("generate tube -o x.ply --points 3000").code, 0);
  // A server whose one worker is held and whose queue takes nothing.
  Gate gate;
  ServerOptions options;
  options.address = "127.0.0.1:0";
  options.workers = 1;
  options.queue_depth = 0;
  options.skeletonize = gate.Fn();
  gate.block = 1;
  auto busy = Server::Start(options);
  ASSERT_TRUE(busy.ok()) << busy.status();
  auto client = Client::Create("127.0.0.1:" + std::to_string((*busy)->port()));
  ASSERT_TRUE(client.ok());
  const std::vector<float> held_cloud = Scan(synthetic::Shape::kTube, 2000, 7);
  auto held = (*client)->SkeletonizeAsync(View(held_cloud), {});
  gate.WaitStarted(1);
  const std::string address = "127.0.0.1:" + std::to_string((*busy)->port());
  Result once = Run("skeletonize x.ply -o y.json --max-attempts 1 --server " + address);
  EXPECT_EQ(once.code, 1) << once.err;
  EXPECT_THAT(once.err, HasSubstr("server busy"));
  Result bad = Run("skeletonize x.ply --max-backoff -1 --server " + address);
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_THAT(bad.err, HasSubstr("--max-backoff"));
  EXPECT_EQ(Run("skeletonize x.ply --max-attempts 2").code, 2);  // needs --server
  gate.Release();
  EXPECT_TRUE(held.get().ok());
  client->reset();
  (*busy)->Shutdown(std::chrono::seconds(10));
}

TEST_F(CliRemote, HealthAndServerInfo) {
  Result h = Run("health --server " + address_);
  EXPECT_EQ(h.code, 0) << h.err;
  EXPECT_THAT(h.out, HasSubstr("SERVING"));
  Result i = Run("server-info --server " + address_);
  EXPECT_EQ(i.code, 0) << i.err;
  EXPECT_THAT(i.out, HasSubstr(std::string("version:             ") + server::Version()));
  EXPECT_THAT(i.out, HasSubstr("workers:             2"));
  EXPECT_THAT(i.out, HasSubstr("queue depth:"));
  EXPECT_EQ(Run("health").code, 2);
  server_->Shutdown(std::chrono::seconds(5));
  server_.reset();
  Result down = Run("health --server " + address_ + " --timeout 5");
  EXPECT_EQ(down.code, 1);
  EXPECT_THAT(down.err, HasSubstr("not reachable"));
  Result remote = Run("skeletonize nothing.ply --server " + address_);
  EXPECT_EQ(remote.code, 1);
}

}  // namespace
}  // namespace ogskel
