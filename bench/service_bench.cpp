// service_bench: the gRPC service against the in-process core, on loopback.
//
//   service_bench [--points 1000000] [--shape tree] [--file PLY] [--repeat 5]
//                 [--tp-points 100000] [--levels 1,2,8,32] [--jobs 100]
//                 [--max-seconds 20] [--workers 0] [--queue-depth 16]
//                 [--skip-overhead] [--skip-throughput] [--without-control]
//
// Everything runs in this process: ogskel::server::Server (ogskel_server_lib,
// listening on 127.0.0.1:0) and ogskel::Client over one channel, so client
// and server share the machine's cores, as an ogskel-server on the same host
// would.
//
// (a) Overhead, on one cloud of --points points (a synthetic scan, seed 1, or
//     --file): --repeat rounds (after two warm-up rounds), each running back
//     to back, and medians over the rounds of
//       - ogskel::skeletonize in process (on the main thread, and on a new
//         thread, as the server's workers run it);
//       - Client::Skeletonize end to end against a server with the real core
//         (and the server's own seconds_total, to split core time from the
//         rest), and its ratio to the in-process run of the same round;
//       - Client::Skeletonize against a server whose ServerOptions::skeletonize
//         returns at once: the time from the call to the hook being entered is
//         the upload (stream + decode into the job's buffer + hand-off to a
//         worker); the whole call adds the (tiny) response;
//     and the number of malloc calls (and bytes) the process makes during one
//     no-op call of --points points versus one of --points / 10: their slope
//     per point shows whether anything allocates per point (malloc, calloc and
//     realloc are counted by wrappers over glibc's, below).
// (b) Throughput: --tp-points clouds (one shared cloud), at each concurrency of
//     --levels: that many client threads call Skeletonize (blocking) over one
//     Client until --jobs jobs are done or --max-seconds have passed; jobs/s,
//     latency p50/p99, retries (RESOURCE_EXHAUSTED when the queue is full)
//     and failures. The server has --workers workers (0 = hardware cores)
//     and --queue-depth queued jobs, the server's defaults.
//
// --without-control: the overhead part's real-core server runs
// ogskel::skeletonize without the job's RunControl (no progress events, no
// deadline checks), to tell their cost from the rest.
//
// Prints Markdown tables to stdout. No assertions: numbers only.
#include <atomic>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/client/client.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/server/server.h"
#include "ogskel/synthetic/shapes.h"

// --- allocation counting ------------------------------------------------------
// glibc lets a program replace malloc by defining malloc, free, calloc and
// realloc; these forward to glibc's own and count calls and bytes.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}
namespace {
std::atomic<std::uint64_t> g_allocs{0};
std::atomic<std::uint64_t> g_alloc_bytes{0};
}  // namespace
extern "C" {
void* malloc(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  g_alloc_bytes.fetch_add(n, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  g_alloc_bytes.fetch_add(n * size, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  g_alloc_bytes.fetch_add(n, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Percentile by the nearest-rank method (p in (0, 100]).
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  std::size_t rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  rank = std::clamp<std::size_t>(rank, 1, v.size());
  return v[rank - 1];
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Args {
  std::uint64_t points = 1'000'000;
  std::string shape = "tree";
  std::string file;
  int repeat = 5;
  std::uint64_t tp_points = 100'000;
  std::vector<int> levels{1, 2, 8, 32};
  int jobs = 100;
  double max_seconds = 20;
  int workers = 0;
  int queue_depth = 16;
  bool overhead = true;
  bool without_control = false;
  bool throughput = true;
};

int Usage(const char* why) {
  std::fprintf(stderr,
               "service_bench: %s\nusage: service_bench [--points N] [--shape tree|tube|...] "
               "[--file PLY] [--repeat R] [--tp-points N] [--levels 1,2,8,32] [--jobs J] "
               "[--max-seconds S] [--workers W] [--queue-depth Q] [--skip-overhead] "
               "[--skip-throughput] [--without-control]\n",
               why);
  return 2;
}

std::vector<float> MakeCloud(const std::string& shape_name, std::uint64_t points) {
  absl::StatusOr<ogskel::synthetic::Shape> shape = ogskel::synthetic::ParseShape(shape_name);
  if (!shape.ok()) {
    std::fprintf(stderr, "service_bench: %s\n", std::string(shape.status().message()).c_str());
    std::exit(2);
  }
  ogskel::synthetic::ScanOptions o;
  o.points = points;
  o.seed = 1;
  return ogskel::synthetic::GenerateScan(*shape, o).xyz;
}

std::unique_ptr<ogskel::server::Server> StartServer(const Args& args,
                                                    ogskel::server::SkeletonizeFn fn) {
  ogskel::server::ServerOptions o;
  o.address = "127.0.0.1:0";
  o.workers = args.workers;
  o.queue_depth = args.queue_depth;
  o.skeletonize = std::move(fn);
  auto server = ogskel::server::Server::Start(o);
  if (!server.ok()) {
    std::fprintf(stderr, "service_bench: server: %s\n", server.status().ToString().c_str());
    std::exit(1);
  }
  return std::move(*server);
}

std::unique_ptr<ogskel::Client> Connect(int port) {
  auto client = ogskel::Client::Create("127.0.0.1:" + std::to_string(port));
  if (!client.ok()) {
    std::fprintf(stderr, "service_bench: client: %s\n", client.status().ToString().c_str());
    std::exit(1);
  }
  return std::move(*client);
}

ogskel::CallOptions Call() {
  ogskel::CallOptions call;
  call.timeout = std::chrono::seconds(600);
  return call;
}

void Die(const absl::Status& s, const char* what) {
  std::fprintf(stderr, "service_bench: %s: %s\n", what, s.ToString().c_str());
  std::exit(1);
}

void Overhead(const Args& args) {
  std::vector<float> xyz;
  std::string what;
  if (!args.file.empty()) {
    absl::StatusOr<ogskel::io::PointCloud> cloud = ogskel::io::ReadPointCloud(args.file);
    if (!cloud.ok()) Die(cloud.status(), args.file.c_str());
    xyz.assign(cloud->xyz.begin(), cloud->xyz.end());
    what = args.file;
  } else {
    xyz = MakeCloud(args.shape, args.points);
    what = "synthetic " + args.shape + " scan, seed 1";
  }
  const ogskel::PointCloudView cloud{xyz.data(), xyz.size() / 3};
  const ogskel::SkeletonizeOptions options;  // defaults, as the server's

  std::printf("### Overhead of the service, %zu points (%s), median of %d%s\n\n", cloud.size,
              what.c_str(), args.repeat,
              args.without_control ? ", server core run without RunControl" : "");
  std::printf("load average before: %s\n\n", LoadAverage().c_str());

  // Two servers: one with the real core, one whose compute returns at once
  // (the time from the call to it being entered is the upload). Every round
  // runs the three measurements back to back, so a change of the machine's
  // load hits all three; one warm-up round first (connections, page faults
  // of the first big allocations, both workers' malloc arenas).
  std::atomic<std::int64_t> entered_ns{0};
  ogskel::server::SkeletonizeFn real;  // null: the server's own ogskel::skeletonize
  if (args.without_control) {
    real = [](ogskel::PointCloudView c, const ogskel::SkeletonizeOptions& o, ogskel::RunControl*) {
      return ogskel::skeletonize(c, o, nullptr);
    };
  }
  auto server = StartServer(args, real);
  auto noop_server = StartServer(args, [&entered_ns](ogskel::PointCloudView c,
                                                      const ogskel::SkeletonizeOptions&,
                                                      ogskel::RunControl*)
                                           -> absl::StatusOr<ogskel::Skeleton> {
    entered_ns.store(Clock::now().time_since_epoch().count(), std::memory_order_release);
    ogskel::Skeleton s;
    ogskel::SkeletonNode node;
    node.position = {c.xyz[0], c.xyz[1], c.xyz[2]};
    s.nodes.push_back(node);
    s.stats.points = c.size;
    return s;
  });
  auto client = Connect(server->port());
  auto noop_client = Connect(noop_server->port());

  std::vector<double> t_local, t_local_thread, t_remote, t_remote_core, t_remote_rest, ratio, t_upload, t_noop;
  for (int r = -2; r < args.repeat; ++r) {  // r < 0: warm-up (twice: two workers)
    auto t = Clock::now();
    absl::StatusOr<ogskel::Skeleton> s = ogskel::skeletonize(cloud, options);
    const double local = SecondsSince(t);
    if (!s.ok()) Die(s.status(), "skeletonize");

    // The same on another thread, as the server's workers run it (a thread
    // other than main: its own malloc arena).
    double local_thread = 0;
    std::thread([&] {
      const auto t0 = Clock::now();
      absl::StatusOr<ogskel::Skeleton> s2 = ogskel::skeletonize(cloud, options);
      local_thread = SecondsSince(t0);
      if (!s2.ok()) Die(s2.status(), "skeletonize (thread)");
    }).join();

    t = Clock::now();
    s = client->Skeletonize(cloud, options, Call());
    const double remote = SecondsSince(t);
    if (!s.ok()) Die(s.status(), "Skeletonize");
    const double core = s->stats.seconds_total;

    t = Clock::now();
    s = noop_client->Skeletonize(cloud, options, Call());
    const double noop = SecondsSince(t);
    if (!s.ok()) Die(s.status(), "Skeletonize (no-op)");
    const std::int64_t entered = entered_ns.load(std::memory_order_acquire);
    const double upload =
        std::chrono::duration<double>(Clock::duration(entered) - t.time_since_epoch()).count();
    if (r < 0) continue;
    t_local.push_back(local);
    t_local_thread.push_back(local_thread);
    t_remote.push_back(remote);
    t_remote_core.push_back(core);
    t_remote_rest.push_back(remote - core);
    ratio.push_back(remote / local - 1.0);
    t_upload.push_back(upload);
    t_noop.push_back(noop);
  }

  // Allocations of one whole no-op call, for the cloud and a tenth of it.
  std::uint64_t allocs_big = 0, bytes_big = 0, allocs_small = 0, bytes_small = 0;
  auto count = [&](ogskel::PointCloudView c, std::uint64_t* n, std::uint64_t* bytes) {
    const std::uint64_t n0 = g_allocs.load(), b0 = g_alloc_bytes.load();
    if (auto s = noop_client->Skeletonize(c, options, Call()); !s.ok()) Die(s.status(), "count");
    *n = g_allocs.load() - n0;
    *bytes = g_alloc_bytes.load() - b0;
  };
  count(cloud, &allocs_big, &bytes_big);
  count({cloud.xyz, cloud.size / 10}, &allocs_small, &bytes_small);
  server->Shutdown(std::chrono::seconds(5));
  noop_server->Shutdown(std::chrono::seconds(5));

  const double local = Median(t_local), remote = Median(t_remote);
  std::printf("| measure | median | min | max |\n|---|--:|--:|--:|\n");
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("| %s | %.1f ms | %.1f ms | %.1f ms |\n", name, 1e3 * Median(v),
                1e3 * *std::min_element(v.begin(), v.end()),
                1e3 * *std::max_element(v.begin(), v.end()));
  };
  row("`ogskel::skeletonize` in process", t_local);
  row("`ogskel::skeletonize` in process, on a new std::thread", t_local_thread);
  row("`Client::Skeletonize` end to end (real core)", t_remote);
  row("  of which the server's core run (`stats.seconds_total`)", t_remote_core);
  row("  the rest: end to end - core run, per round", t_remote_rest);
  row("upload: call start to the no-op compute entered (stream + decode + hand-off)", t_upload);
  row("`Client::Skeletonize` end to end, no-op compute", t_noop);
  std::printf("\n");
  std::printf("- overhead of the service, end to end / in process - 1: **%+.1f %%** per round "
              "(median of the rounds; min %+.1f %%, max %+.1f %%), %+.1f %% as the ratio of the "
              "medians (target <= 20 %%); what the service adds around the core run (end to end - "
              "the server's `seconds_total`): %.1f ms median = %+.1f %% of in process\n",
              100.0 * Median(ratio), 100.0 * *std::min_element(ratio.begin(), ratio.end()),
              100.0 * *std::max_element(ratio.begin(), ratio.end()), 100.0 * (remote / local - 1.0),
              1e3 * Median(t_remote_rest), 100.0 * Median(t_remote_rest) / local);
  std::printf("- upload of %zu points (%.1f MB): **%.1f ms** median (target <= 50 ms), %.0f MB/s\n",
              cloud.size, 12e-6 * static_cast<double>(cloud.size), 1e3 * Median(t_upload),
              12e-6 * static_cast<double>(cloud.size) / Median(t_upload));
  const std::size_t chunk = Call().chunk_points;
  const std::size_t small = cloud.size / 10;
  const double extra_points = static_cast<double>(cloud.size - small);
  const double extra_chunks = static_cast<double>((cloud.size + chunk - 1) / chunk) -
                              static_cast<double>((small + chunk - 1) / chunk);
  const double extra_allocs = static_cast<double>(allocs_big) - static_cast<double>(allocs_small);
  const double extra_bytes = static_cast<double>(bytes_big) - static_cast<double>(bytes_small);
  std::printf("- malloc/calloc/realloc calls during one whole no-op call (client + server, this "
              "process): %llu for %zu points (%.1f MB allocated), %llu for %zu points (%.1f MB); "
              "the difference: %.5f calls per point, %.1f per %zu-point upload chunk, %.2f bytes "
              "allocated per byte of points (12 B/point)\n\n",
              static_cast<unsigned long long>(allocs_big), cloud.size,
              1e-6 * static_cast<double>(bytes_big), static_cast<unsigned long long>(allocs_small),
              small, 1e-6 * static_cast<double>(bytes_small), extra_allocs / extra_points,
              extra_chunks > 0 ? extra_allocs / extra_chunks : 0.0, chunk,
              extra_bytes / (12.0 * extra_points));
  std::printf("load average after: %s\n\n", LoadAverage().c_str());
}

void Throughput(const Args& args) {
  std::vector<float> xyz = MakeCloud(args.shape, args.tp_points);
  const ogskel::PointCloudView cloud{xyz.data(), xyz.size() / 3};
  const ogskel::SkeletonizeOptions options;
  auto server = StartServer(args, nullptr);
  auto client = Connect(server->port());
  if (auto s = client->Skeletonize(cloud, options, Call()); !s.ok()) Die(s.status(), "warm-up");

  std::printf("### Throughput, %zu-point clouds (synthetic %s scan, seed 1), %d workers, "
              "queue depth %d, up to %d jobs or %.0f s per level\n\n",
              cloud.size, args.shape.c_str(), server->workers(), args.queue_depth, args.jobs,
              args.max_seconds);
  std::printf("load average before: %s\n\n", LoadAverage().c_str());
  std::printf("| concurrency | jobs | failed | retries | wall s | jobs/s | p50 ms | p99 ms | max ms |\n"
              "|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
  for (int level : args.levels) {
    std::atomic<int> next{0};
    std::atomic<int> failed{0};
    std::atomic<int> retries{0};
    std::mutex mu;
    std::vector<double> latencies;
    const auto start = Clock::now();
    const auto stop = start + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(args.max_seconds));
    std::vector<std::thread> threads;
    for (int i = 0; i < level; ++i) {
      threads.emplace_back([&] {
        while (next.fetch_add(1) < args.jobs && Clock::now() < stop) {
          ogskel::CallOptions call = Call();
          call.on_retry = [&](const absl::Status&, int, std::chrono::milliseconds) {
            retries.fetch_add(1);
          };
          const auto t = Clock::now();
          absl::StatusOr<ogskel::Skeleton> s = client->Skeletonize(cloud, options, call);
          const double dt = SecondsSince(t);
          if (!s.ok()) {
            failed.fetch_add(1);
            continue;
          }
          std::lock_guard<std::mutex> lock(mu);
          latencies.push_back(dt);
        }
      });
    }
    for (std::thread& t : threads) t.join();
    const double wall = SecondsSince(start);
    const std::size_t done = latencies.size();
    std::printf("| %d | %zu | %d | %d | %.2f | %.1f | %.1f | %.1f | %.1f |\n", level, done,
                failed.load(), retries.load(), wall, static_cast<double>(done) / wall,
                1e3 * Percentile(latencies, 50), 1e3 * Percentile(latencies, 99),
                1e3 * Percentile(latencies, 100));
    std::fflush(stdout);
  }
  std::printf("\nload average after: %s\n\n", LoadAverage().c_str());
  server->Shutdown(std::chrono::seconds(5));
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        Usage(("missing value after " + a).c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--points") {
      args.points = std::stoull(value());
    } else if (a == "--shape") {
      args.shape = value();
    } else if (a == "--file") {
      args.file = value();
    } else if (a == "--repeat") {
      args.repeat = std::max(1, std::stoi(value()));
    } else if (a == "--tp-points") {
      args.tp_points = std::stoull(value());
    } else if (a == "--levels") {
      args.levels.clear();
      const std::string v = value();
      for (std::size_t p = 0; p < v.size();) {
        const std::size_t q = std::min(v.find(',', p), v.size());
        args.levels.push_back(std::max(1, std::stoi(v.substr(p, q - p))));
        p = q + 1;
      }
    } else if (a == "--jobs") {
      args.jobs = std::max(1, std::stoi(value()));
    } else if (a == "--max-seconds") {
      args.max_seconds = std::stod(value());
    } else if (a == "--workers") {
      args.workers = std::stoi(value());
    } else if (a == "--queue-depth") {
      args.queue_depth = std::stoi(value());
    } else if (a == "--skip-overhead") {
      args.overhead = false;
    } else if (a == "--without-control") {
      args.without_control = true;
    } else if (a == "--skip-throughput") {
      args.throughput = false;
    } else if (a == "-h" || a == "--help") {
      Usage("help");
      return 0;
    } else {
      return Usage(("unknown argument " + a).c_str());
    }
  }
  if (args.points < 10 || args.tp_points < 1) return Usage("--points must be >= 10");
  if (absl::Status s = ogskel::server::ConfigureLogging("error", "text"); !s.ok()) {
    Die(s, "logging");
  }
  if (args.overhead) Overhead(args);
  if (args.throughput) Throughput(args);
  return 0;
}
