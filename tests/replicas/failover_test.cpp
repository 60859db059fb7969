// Replica failover: several ogskel-server processes behind one ogskel::Client
// (an ipv4: address list, round_robin); one replica is killed with SIGKILL
// while it has jobs, and every job must still complete, once, with the
// skeleton the in-process ogskel::skeletonize gives.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "ogskel/client/client.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/synthetic/shapes.h"
#include "support/dns_server.h"
#include "support/same_skeleton.h"
#include "support/scan.h"
#include "support/server_process.h"

namespace ogskel {
namespace {

using testing_support::ExpectSameSkeleton;
using testing_support::JsonField;
using testing_support::Scan;
using testing_support::ServerProcess;
using testing_support::View;


// "The server went away" as a caller sees it: what a retry must cover.
bool MeansServerWentAway(absl::StatusCode code) {
  return code == absl::StatusCode::kUnavailable;
}

// CallsWaiter destroys the client when it goes out of scope, which waits for
// its calls: declared after what the calls' callbacks use, it keeps a failed
// ASSERT from returning under running callbacks.
struct CallsWaiter {
  std::unique_ptr<Client>* client;
  ~CallsWaiter() { client->reset(); }
};

// Replicas starts n servers, a client per server (pick_first, for health and
// ServerInfo of that one) and one client over all of them.
class Replicas : public ::testing::Test {
 protected:
  void StartReplicas(int n, std::vector<std::string> flags) {
    std::string target = "ipv4:";
    for (int i = 0; i < n; ++i) {
      servers_.push_back(std::make_unique<ServerProcess>(flags));
      ServerProcess& s = *servers_.back();
      ASSERT_TRUE(s.WaitStarted()) << "server " << i << " did not start:\n" << s.Log();
      ClientOptions one;
      one.load_balancing_policy = "pick_first";
      auto c = Client::Create(s.address(), one);
      ASSERT_TRUE(c.ok()) << c.status();
      ASSERT_TRUE(s.WaitServing(c->get())) << "server " << i << " is not serving:\n" << s.Log();
      direct_.push_back(std::move(*c));
      target += (i ? "," : "") + s.address();
    }
    auto c = Client::Create(target);
    ASSERT_TRUE(c.ok()) << c.status();
    client_ = std::move(*c);
  }

  // JobsLogged counts server i's job log lines with code OK whose client id
  // starts with `prefix`.
  int JobsLogged(std::size_t i, const std::string& prefix) const {
    int n = 0;
    for (const std::string& line : servers_[i]->LogLines("job")) {
      if (JsonField(line, "code") == "OK" && JsonField(line, "client_id").rfind(prefix, 0) == 0)
        ++n;
    }
    return n;
  }

  // ConnectAll makes small calls through client_ until every server has
  // logged one (bounded): round_robin only spreads calls over the replicas
  // it is connected to, and the first calls may all go to the first one up.
  void ConnectAll() {
    const std::vector<float> small = Scan(synthetic::Shape::kTube, 2000, 99);
    for (int call = 0;; ++call) {
      bool all = true;
      for (std::size_t i = 0; i < servers_.size(); ++i) all = all && JobsLogged(i, "warmup-") > 0;
      if (all) return;
      ASSERT_LT(call, 100) << "round_robin never reached every replica";
      CallOptions o;
      o.client_job_id = "warmup-" + std::to_string(call);
      auto r = client_->Skeletonize(View(small), {}, o);
      ASSERT_TRUE(r.ok()) << r.status();
    }
  }

  void KillDuring(bool (*phase_reached)(const ServerInfo&), std::size_t chunk_points);

  std::vector<std::unique_ptr<ServerProcess>> servers_;
  std::vector<std::unique_ptr<Client>> direct_;
  std::unique_ptr<Client> client_;
};

TEST_F(Replicas, KilledReplicaMidBatchLosesAndDuplicatesNoJob) {
  // One worker each: a replica's jobs wait in its queue, so the one killed
  // has a job running and more queued.
  ASSERT_NO_FATAL_FAILURE(StartReplicas(3, {"--workers=1", "--queue-depth=16"}));
  ASSERT_NO_FATAL_FAILURE(ConnectAll());

  constexpr int kJobs = 30;
  const synthetic::Shape shapes[] = {synthetic::Shape::kTree, synthetic::Shape::kY,
                                     synthetic::Shape::kRing, synthetic::Shape::kTube};
  std::vector<std::vector<float>> clouds;
  std::vector<Skeleton> expected;
  for (int i = 0; i < kJobs; ++i) {
    clouds.push_back(Scan(shapes[i % 4], 40000 + 1000 * i, 100 + i));
    auto local = skeletonize(View(clouds.back()), {});
    ASSERT_TRUE(local.ok()) << local.status();
    expected.push_back(std::move(*local));
  }

  std::mutex mu;
  std::condition_variable cv;
  std::vector<int> calls_done(kJobs, 0);
  std::vector<absl::StatusOr<Skeleton>> results(kJobs, absl::UnknownError("no result"));
  std::vector<int> retries(kJobs, 0);
  std::map<std::string, int> retry_statuses;  // "CODE: message" -> count
  std::map<std::string, absl::StatusCode> retry_codes;
  int done = 0;
  // On any exit, first wait for the calls: their callbacks use the above.
  const CallsWaiter waiter{&client_};
  for (int i = 0; i < kJobs; ++i) {
    CallOptions call;
    call.timeout = std::chrono::minutes(5);
    call.client_job_id = "batch-" + std::to_string(i);
    call.on_retry = [&, i](const absl::Status& s, int, std::chrono::milliseconds) {
      std::lock_guard<std::mutex> lock(mu);
      ++retries[i];
      const std::string key = absl::StatusCodeToString(s.code()) + ": " + std::string(s.message());
      ++retry_statuses[key];
      retry_codes[key] = s.code();
    };
    client_->SkeletonizeAsync(View(clouds[i]), {}, call, [&, i](absl::StatusOr<Skeleton> r) {
      std::lock_guard<std::mutex> lock(mu);
      ++calls_done[i];
      results[i] = std::move(r);
      ++done;
      cv.notify_all();
    });
  }

  // Kill replica 0 once it has finished a batch job (its log shows it served
  // the batch) while it runs another: bounded polling of its ServerInfo.
  // (Running 0 and queued 0 do not mean it is done: uploads may be under way.)
  ServerProcess& victim = *servers_[0];
  std::uint32_t victim_running = 0, victim_queued = 0;
  const auto poll_deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (true) {
    ASSERT_LT(std::chrono::steady_clock::now(), poll_deadline) << "replica 0 never had a job";
    {
      std::lock_guard<std::mutex> lock(mu);
      ASSERT_LT(done, kJobs) << "the batch ended before replica 0 could be killed";
    }
    if (JobsLogged(0, "batch-") > 0) {
      auto info = direct_[0]->GetServerInfo();
      ASSERT_TRUE(info.ok()) << info.status();
      if (info->running > 0) {
        victim_running = info->running;
        victim_queued = info->queued;
        break;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  victim.Kill();
  int done_at_kill;
  {
    std::lock_guard<std::mutex> lock(mu);
    done_at_kill = done;
  }
  std::printf("killed replica 0 (running %u, queued %u) after %d of %d jobs\n", victim_running,
              victim_queued, done_at_kill, kJobs);

  {
    std::unique_lock<std::mutex> lock(mu);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::minutes(6), [&] { return done == kJobs; }))
        << done << " of " << kJobs << " jobs finished";
  }
  // Give a late duplicate callback a chance to show: none may come.
  client_.reset();  // waits for every call
  std::lock_guard<std::mutex> lock(mu);
  EXPECT_LT(done_at_kill, kJobs);
  int retried = 0;
  for (int i = 0; i < kJobs; ++i) {
    EXPECT_EQ(calls_done[i], 1) << "job " << i;
    ASSERT_TRUE(results[i].ok()) << "job " << i << ": " << results[i].status();
    ExpectSameSkeleton(*results[i], expected[i]);
    if (retries[i] > 0) ++retried;
  }
  // The killed replica's jobs were retried elsewhere. (Not necessarily all
  // of the running and queued it reported: one may have finished between
  // that answer and the kill.)
  std::printf("%d jobs retried\n", retried);
  EXPECT_GT(retried, 0);
  for (const auto& [status, count] : retry_statuses) {
    EXPECT_TRUE(MeansServerWentAway(retry_codes.at(status))) << status;
    std::printf("retried %dx after %s\n", count, status.c_str());
  }
  // The survivors served batch jobs (and the victim did before it died).
  for (std::size_t i = 0; i < servers_.size(); ++i) {
    std::printf("replica %zu logged %d batch jobs OK\n", i, JobsLogged(i, "batch-"));
    EXPECT_GT(JobsLogged(i, "batch-"), 0) << "replica " << i;
  }
  // Every batch job is in some survivor's log or was answered by the victim:
  // the survivors together logged at least the jobs the victim did not.
  std::set<std::string> served;
  for (std::size_t i = 0; i < servers_.size(); ++i) {
    for (const std::string& line : servers_[i]->LogLines("job")) {
      if (JsonField(line, "code") == "OK") served.insert(JsonField(line, "client_id"));
    }
  }
  for (int i = 0; i < kJobs; ++i) {
    EXPECT_EQ(served.count("batch-" + std::to_string(i)), 1u) << "job " << i;
  }
  for (std::size_t i = 1; i < servers_.size(); ++i) {
    EXPECT_TRUE(servers_[i]->Alive()) << "replica " << i;
  }
}

// KillWhile starts one call over two replicas, kills the replica that has
// it once `phase_reached` holds for that replica's ServerInfo, and expects
// the call to complete on the other one with the in-process result.
void Replicas::KillDuring(bool (*phase_reached)(const ServerInfo&), std::size_t chunk_points) {
  ASSERT_NO_FATAL_FAILURE(StartReplicas(2, {"--workers=1"}));
  ASSERT_NO_FATAL_FAILURE(ConnectAll());
  const std::vector<float> xyz = Scan(synthetic::Shape::kTree, 300000, 5);
  auto local = skeletonize(View(xyz), {});
  ASSERT_TRUE(local.ok()) << local.status();

  std::mutex mu;
  std::vector<absl::Status> retried;
  CallOptions call;
  call.timeout = std::chrono::minutes(5);
  call.chunk_points = chunk_points;
  call.client_job_id = "single";
  call.on_retry = [&](const absl::Status& s, int, std::chrono::milliseconds) {
    std::lock_guard<std::mutex> lock(mu);
    retried.push_back(s);
  };
  const CallsWaiter waiter{&client_};
  auto f = client_->SkeletonizeAsync(View(xyz), {}, call);

  std::size_t victim = servers_.size();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (victim == servers_.size()) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no replica reached the phase";
    ASSERT_NE(f.wait_for(std::chrono::milliseconds(1)), std::future_status::ready)
        << "the call ended before a replica could be killed";
    for (std::size_t i = 0; i < servers_.size(); ++i) {
      auto info = direct_[i]->GetServerInfo();
      ASSERT_TRUE(info.ok()) << info.status();
      if (phase_reached(*info)) victim = i;
    }
  }
  servers_[victim]->Kill();
  auto r = f.get();
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectSameSkeleton(*r, *local);
  std::lock_guard<std::mutex> lock(mu);
  ASSERT_FALSE(retried.empty()) << "the call finished on the killed replica";
  for (const absl::Status& s : retried) {
    std::printf("retried after %s\n", s.ToString().c_str());
    EXPECT_TRUE(MeansServerWentAway(s.code())) << s;
  }
  EXPECT_EQ(JobsLogged(1 - victim, "single"), 1);
}

TEST_F(Replicas, ReplicaKilledMidUploadIsRetriedOnTheOther) {
  // Small chunks: the upload takes long enough to be caught in the middle.
  KillDuring(
      [](const ServerInfo& i) { return i.memory_used_bytes > 0 && i.running == 0 && i.queued == 0; },
      64);
}

TEST_F(Replicas, ReplicaKilledMidRunIsRetriedOnTheOther) {
  KillDuring([](const ServerInfo& i) { return i.running > 0; }, 65536);
}


// A client of a name that resolves to the replicas (a headless Service)
// connects to those there are; it re-resolves only when a connection closes.
// --max-connection-age closes them now and then, so a replica started later
// (the HPA scaling up) gets calls too. The name is served by a DNS server of
// the test's own; the replicas listen on two loopback addresses with the same
// port, as pods do.
TEST(LateReplica, AClientSpreadsOverAReplicaStartedAfterItConnected) {
  testing_support::DnsServer dns;
  ASSERT_GT(dns.port(), 0);
  const std::vector<std::string> flags = {"--workers=1", "--max-connection-age=1",
                                          "--max-connection-age-grace=60"};
  auto with = [&](std::string address) {
    std::vector<std::string> f = flags;
    f.push_back("--address=" + address);
    return f;
  };
  ServerProcess first(with("127.0.0.2:0"));
  ASSERT_TRUE(first.WaitStarted()) << first.Log();
  const std::string port = std::to_string(first.port());
  dns.SetAddresses({"127.0.0.2"});
  auto client = Client::Create("dns://127.0.0.1:" + std::to_string(dns.port()) +
                               "/replicas.test:" + port);
  ASSERT_TRUE(client.ok()) << client.status();
  const std::vector<float> small = Scan(synthetic::Shape::kTube, 2000, 5);
  CallOptions call;
  call.timeout = std::chrono::seconds(60);
  call.client_job_id = "before";
  auto r = (*client)->Skeletonize(View(small), {}, call);
  ASSERT_TRUE(r.ok()) << r.status();

  // The second replica starts (on the same port, another address) and the
  // name resolves to both from now on.
  ServerProcess second(with("127.0.0.3:" + port));
  ASSERT_TRUE(second.WaitStarted()) << second.Log();
  dns.SetAddresses({"127.0.0.2", "127.0.0.3"});
  // gRPC re-resolves at most every 30 s: bounded well above that.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int calls = 0;
  while (second.LogLines("job").empty()) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline)
        << calls << " calls, none reached the later replica; DNS queries: " << dns.queries();
    call.client_job_id = "after-" + std::to_string(calls++);
    r = (*client)->Skeletonize(View(small), {}, call);
    ASSERT_TRUE(r.ok()) << r.status();
    // Paces the calls (one job log line each), not a wait for anything.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::printf("the later replica got a call after %d calls\n", calls);
  EXPECT_GE(dns.queries(), 2);
  client->reset();
}

}  // namespace
}  // namespace ogskel
