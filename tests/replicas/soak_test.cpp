// Soak: one ogskel-server process (2 workers, a small queue and a small
// memory budget) under 10 x workers client loops submitting jobs for a
// bounded time (OGSKEL_SOAK_SECONDS, default 60), loopback only. Asserts
// behaviour, never timing: every job ends OK with the right skeleton, the
// only errors on the way are RESOURCE_EXHAUSTED (retried), the server stays
// alive, healthy and within its memory budget, and its peak RSS stays below a
// generous bound (baseline + budget terms, so a per-job leak shows). The
// figures (jobs/s, latency, retries, RSS) are printed, not asserted.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "ogskel/client/client.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/synthetic/shapes.h"
#include "support/scan.h"
#include "support/server_process.h"

namespace ogskel {
namespace {

using Clock = std::chrono::steady_clock;
using testing_support::ServerProcess;

constexpr int kWorkers = 2;
constexpr int kLoops = 10 * kWorkers;
constexpr int kQueueDepth = 2;
// Room for about 8 of the clouds below at once: 20 loops also meet the
// budget's RESOURCE_EXHAUSTED, not only the queue's.
constexpr std::uint64_t kBudgetBytes = 2u << 20;

// SoakSeconds reads OGSKEL_SOAK_SECONDS (1 .. 3600; default 60).
double SoakSeconds() {
  const char* v = std::getenv("OGSKEL_SOAK_SECONDS");
  if (v == nullptr || *v == '\0') return 60;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(s >= 1 && s <= 3600)) return -1;
  return s;
}

// ProcStatusKb reads a "Name:   123 kB" field of /proc/<pid>/status; 0 when
// the process or field is gone.
std::uint64_t ProcStatusKb(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::strtoull(line.c_str() + field.size() + 1, nullptr, 10);
  }
  return 0;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

TEST(Soak, LoadWithinBudgetEveryJobOkOrRetriedResourceExhausted) {
  const double seconds = SoakSeconds();
  ASSERT_GT(seconds, 0) << "OGSKEL_SOAK_SECONDS must be a number of seconds, 1 .. 3600";

  ServerProcess server({"--workers=" + std::to_string(kWorkers),
                        "--queue-depth=" + std::to_string(kQueueDepth),
                        "--memory-budget-bytes=" + std::to_string(kBudgetBytes)});
  ASSERT_TRUE(server.WaitStarted()) << server.Log();
  auto made = Client::Create(server.address());
  ASSERT_TRUE(made.ok()) << made.status();
  std::unique_ptr<Client> client = std::move(*made);
  ASSERT_TRUE(server.WaitServing(client.get())) << server.Log();

  // A few clouds (10k .. 24k points) and their in-process skeletons.
  const synthetic::Shape shapes[] = {synthetic::Shape::kTube, synthetic::Shape::kRing,
                                     synthetic::Shape::kY, synthetic::Shape::kTree};
  std::vector<std::vector<float>> clouds;
  std::vector<Skeleton> expected;
  for (int i = 0; i < 8; ++i) {
    clouds.push_back(testing_support::Scan(shapes[i % 4], 10000 + 2000 * i, 500 + i));
    auto local = skeletonize({clouds.back().data(), clouds.back().size() / 3}, {});
    ASSERT_TRUE(local.ok()) << local.status();
    expected.push_back(std::move(*local));
  }

  // Baseline: the server's RSS after one job, idle.
  {
    auto r = client->Skeletonize({clouds[0].data(), clouds[0].size() / 3}, {});
    ASSERT_TRUE(r.ok()) << r.status();
  }
  const std::uint64_t baseline_kb = ProcStatusKb(server.pid(), "VmRSS");
  ASSERT_GT(baseline_kb, 0u);

  std::mutex mu;
  std::vector<double> latencies;  // seconds per job, first attempt to result
  std::map<std::string, int> errors;  // final errors: "CODE: message" -> count
  std::map<absl::StatusCode, std::int64_t> retries;
  int wrong = 0;
  std::atomic<bool> stop{false};
  std::vector<std::thread> loops;
  const auto start = Clock::now();
  for (int t = 0; t < kLoops; ++t) {
    loops.emplace_back([&, t] {
      for (int n = 0; !stop.load(); ++n) {
        const std::size_t c = (t + n) % clouds.size();
        // Retries bounded by the call's deadline, not by a count (the
        // default): under this load a job may be refused many times before
        // a worker is free.
        CallOptions call;
        call.timeout = std::chrono::seconds(120);
        call.retry.initial_backoff = std::chrono::milliseconds(20);
        call.retry.max_backoff = std::chrono::milliseconds(500);
        call.client_job_id = "soak-" + std::to_string(t) + "-" + std::to_string(n);
        call.on_retry = [&](const absl::Status& s, int, std::chrono::milliseconds) {
          std::lock_guard<std::mutex> lock(mu);
          ++retries[s.code()];
        };
        const auto t0 = Clock::now();
        auto r = client->Skeletonize({clouds[c].data(), clouds[c].size() / 3}, {}, call);
        const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
        std::lock_guard<std::mutex> lock(mu);
        if (!r.ok()) {
          ++errors[r.status().ToString()];
          continue;
        }
        latencies.push_back(dt);
        const Skeleton& e = expected[c];
        const bool same =
            r->nodes.size() == e.nodes.size() && r->edges == e.edges &&
            std::equal(r->nodes.begin(), r->nodes.end(), e.nodes.begin(),
                       [](const auto& a, const auto& b) {
                         return a.position == b.position && a.radius == b.radius;
                       });
        if (!same) ++wrong;
      }
    });
  }

  // Watch the server while the loops run: its reported memory against its
  // budget, its RSS, that it lives.
  std::uint64_t peak_used = 0, peak_rss_kb = 0, over_budget = 0, samples = 0;
  bool died = false;
  while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
    CallOptions call;
    call.timeout = std::chrono::seconds(10);
    auto info = client->GetServerInfo(call);
    if (info.ok()) {
      ++samples;
      peak_used = std::max(peak_used, info->memory_used_bytes);
      if (info->memory_used_bytes > info->memory_budget_bytes) ++over_budget;
    }
    peak_rss_kb = std::max(peak_rss_kb, ProcStatusKb(server.pid(), "VmRSS"));
    if (!server.Alive()) {
      died = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  stop = true;
  for (auto& t : loops) t.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const std::uint64_t hwm_kb = ProcStatusKb(server.pid(), "VmHWM");

  std::lock_guard<std::mutex> lock(mu);
  std::int64_t retried = 0;
  for (const auto& [code, n] : retries) retried += n;
  std::printf("soak: %.0f s, %d loops, %d workers, queue %d, budget %llu B\n", elapsed, kLoops,
              kWorkers, kQueueDepth, static_cast<unsigned long long>(kBudgetBytes));
  std::printf("soak: %zu jobs OK, %.1f jobs/s, %lld retries (%lld RESOURCE_EXHAUSTED)\n",
              latencies.size(), latencies.size() / elapsed, static_cast<long long>(retried),
              static_cast<long long>(retries[absl::StatusCode::kResourceExhausted]));
  std::printf("soak: latency p50 %.3f s, p99 %.3f s, max %.3f s\n", Percentile(latencies, 0.5),
              Percentile(latencies, 0.99), Percentile(latencies, 1.0));
  std::printf("soak: server RSS baseline %.1f MiB, peak sampled %.1f MiB, VmHWM %.1f MiB; "
              "peak memory_used_bytes %llu (%llu samples)\n",
              baseline_kb / 1024.0, peak_rss_kb / 1024.0, hwm_kb / 1024.0,
              static_cast<unsigned long long>(peak_used), static_cast<unsigned long long>(samples));

  ASSERT_FALSE(died) << "the server died:\n" << server.Log();
  EXPECT_GT(latencies.size(), 0u);
  for (const auto& [error, n] : errors) ADD_FAILURE() << n << " jobs failed: " << error;
  for (const auto& [code, n] : retries) {
    EXPECT_EQ(code, absl::StatusCode::kResourceExhausted)
        << n << " retries after " << absl::StatusCodeToString(code);
  }
  EXPECT_EQ(wrong, 0) << "results that differ from the in-process skeleton";
  EXPECT_GT(samples, 0u);
  EXPECT_EQ(over_budget, 0u) << "ServerInfo reported memory_used_bytes above the budget";
  EXPECT_LE(peak_used, kBudgetBytes);
  // Generous: the budget bounds buffered points only; computing, gRPC's
  // buffers and (under ASan) the allocator's quarantine come on top. A leak
  // of even a fraction of each job's cloud over thousands of jobs exceeds it.
  const std::uint64_t bound_kb = baseline_kb + 4 * kBudgetBytes / 1024 + 512 * 1024;
  EXPECT_LE(hwm_kb, bound_kb) << "server peak RSS (VmHWM) in kB";
  EXPECT_LE(peak_rss_kb, bound_kb) << "server sampled RSS in kB";

  // Still serving, and it gives the budget back once idle.
  auto health = client->CheckHealth();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, HealthStatus::kServing);
  const auto idle_deadline = Clock::now() + std::chrono::seconds(30);
  while (true) {
    auto info = client->GetServerInfo();
    ASSERT_TRUE(info.ok()) << info.status();
    if (info->memory_used_bytes == 0 && info->running == 0 && info->queued == 0) break;
    ASSERT_LT(Clock::now(), idle_deadline) << "the server kept memory or jobs after the load";
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(server.Alive());
}

}  // namespace
}  // namespace ogskel
