// ogskel skeletonize INPUT... : curve skeletons of point-cloud files.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "commands.h"
#include "common.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/labelled_cloud.h"
#include "ogskel/formats/local_frame.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "option_flags.h"
#include "output_plan.h"
#include "progress.h"
#include "remote_args.h"
#ifdef OGSKEL_REMOTE_BY_EXEC
#include "remote_exec.h"
#endif
#ifdef OGSKEL_WITH_SERVICE
#include "ogskel/client/client.h"
#endif

namespace ogskel::cli {
namespace {

namespace fs = std::filesystem;
constexpr const char* kCmd = "skeletonize";

std::string Plural(std::uint64_t n, const char* one, const char* many) {
  return absl::StrCat(n, " ", n == 1 ? one : many);
}

std::string Timings(const SkeletonStats& s) {
  return absl::StrFormat(
      "validate %.3f s, octree %.3f s, graph %.3f s, reduce %.3f s, refine %.3f s, total %.3f s",
      s.seconds_validate, s.seconds_octree, s.seconds_graph, s.seconds_reduce, s.seconds_refine,
      s.seconds_total);
}

}  // namespace

const char* SkeletonizeHelp() {
  static const std::string help = absl::StrCat(
      "Usage: ogskel skeletonize INPUT... [-o OUTPUT|DIR] [options]\n"
      "\n"
      "Computes the Octree-graph curve skeleton of each INPUT point cloud and writes it.\n"
      "Default output: INPUT with its extension replaced by .skeleton.json. With several\n"
      "inputs, -o names a directory (created if missing) that receives\n"
      "DIR/<stem>.skeleton.<ext> for each input. INPUT - reads standard input (one input\n"
      "only; the output then defaults to standard output), -o - writes standard output.\n"
      "Outputs are written to a temporary file beside them and renamed into place, so a\n"
      "failed write leaves the old file as it was; an output that is an input is refused.\n"
      "Positions are written in the input's own coordinates: georeferenced clouds (LAS,\n"
      "double PLY/PCD, text) are computed relative to an origin in double precision.\n"
      "\n"
      "Options:\n"
      "  -o, --output PATH          output file, or directory (several inputs need one)\n"
      "  --format F                 json, ply, obj or swc (default: from -o's extension, else json)\n"
      "  --labels FILE              write each point's node index (one per line, -1 = none;\n"
      "                             0-based, the JSON \"id\"s; in SWC see its `# node-index`\n"
      "                             line); one input only\n"
      "  --labels-ply FILE          write the points with their node index (PLY: double x y z,\n"
      "                             int node; -1 = none), e.g. for CloudCompare; one input only\n"
      "  --input-format F           auto, ply, xyz, pcd, las, obj, stl or off (default auto)\n"
      "  --max-points N             refuse inputs of more than N points (default ",
      kDefaultMaxPoints,
      ", as\n"
      "                             ogskel-server's --max-points; 0 = no limit); with --server\n"
      "                             the server's own limit applies too\n"
      "  --skip-existing            skip an input whose output file exists (resuming a batch)\n"
      "  --jobs N                   inputs in flight at once (default 1); an overall progress\n"
      "                             bar with N > 1\n"
      "  --timings                  print each run's per-phase times on stderr (never in the\n"
      "                             output, which stays the same byte for byte)\n"
      "  -q, --quiet                no summary line per file\n"
      "  --server ADDR              run on the ogskel service at ADDR instead of locally:\n"
      "                             host:port, dns:///name:port or ipv4:a:p,b:p (calls are\n"
      "                             spread round-robin over the addresses)\n"
      "  --timeout S                with --server: deadline per input, seconds, retries\n"
      "                             included (default 600)\n"
      "  --max-attempts N           with --server: attempts per input when the server is busy\n"
      "                             or unreachable; 0 = until --timeout (default 0)\n"
      "  --max-backoff S            with --server: longest wait between attempts, seconds,\n"
      "                             unless the server asks for longer (default 2)\n"
      "  -h, --help                 show this help\n"
      "\n"
      "The skeletonizer's options (every field of ogskel::SkeletonizeOptions; the same\n"
      "locally and with --server; '_' works for '-'):\n",
      CoreOptionHelp(),
      "\n"
      "With --server, the connection's security:\n" OGSKEL_CLI_SECURITY_HELP
      "\n"
      "After each file a summary line goes to stderr; a progress bar is shown when stderr\n"
      "is a terminal and the run takes more than half a second.\n");
  return help.c_str();
}

int RunSkeletonize(const std::vector<std::string>& argv) {
  Args args;
  int code = 0;
  std::vector<OptionSpec> specs = {{"output", 'o', true},     {"format", 0, true},
                                   {"labels", 0, true},       {"labels-ply", 0, true},
                                   {"input-format", 0, true}, {"max-points", 0, true},
                                   {"skip-existing", 0, false}, {"timings", 0, false},
                                   {"quiet", 'q', false},     {"server", 0, true},
                                   {"jobs", 0, true},         {"timeout", 0, true},
                                   {"max-attempts", 0, true}, {"max-backoff", 0, true}};
  for (OptionSpec& spec : CoreOptionSpecs()) specs.push_back(std::move(spec));
  for (OptionSpec& spec : SecuritySpecs()) specs.push_back(std::move(spec));
  if (!ParseCommandLine(kCmd, specs, argv, &args, &code)) return code;
  if (args.Has("help")) {
    std::fputs(SkeletonizeHelp(), stdout);
    return kExitOk;
  }
#ifdef OGSKEL_REMOTE_BY_EXEC
  // Before anything is checked or created: ogskel-remote does it all again.
  if (args.Has("server")) return RunInRemoteBinary();
#endif
  const std::vector<std::string>& inputs = args.positionals();
  if (inputs.empty()) return UsageError(kCmd, "missing INPUT file");

  absl::StatusOr<SkeletonizeOptions> parsed_options = CoreOptionsFromArgs(args);
  if (!parsed_options.ok()) return UsageError(kCmd, parsed_options.status());
  SkeletonizeOptions options = *parsed_options;
  const auto labels = args.Value("labels");
  const auto labels_ply = args.Value("labels-ply");
  options.compute_labels = labels.has_value() || labels_ply.has_value();

  io::CloudFormat input_format = io::CloudFormat::kAuto;
  if (auto name = args.Value("input-format")) {
    auto parsed = io::ParseCloudFormat(*name);
    if (!parsed.ok()) return UsageError(kCmd, parsed.status());
    input_format = *parsed;
  }
  absl::StatusOr<OutputPlan> plan = PlanOutputs(inputs, args.Value("output"), args.Value("format"),
                                                labels, labels_ply);
  if (!plan.ok()) return UsageError(kCmd, plan.status());
  if (absl::Status s = CreateOutputDirectory(*plan); !s.ok()) return Failure(std::string(s.message()));

  const auto server = args.Value("server");
  auto jobs = args.GetUint("jobs", 1, 1, 1024);
  if (!jobs.ok()) return UsageError(kCmd, jobs.status());
  auto timeout = args.GetDouble("timeout", 600, 0.001, 1e7);
  if (!timeout.ok()) return UsageError(kCmd, timeout.status());
  auto max_points = args.GetUint("max-points", kDefaultMaxPoints, 0, ~std::uint64_t{0});
  if (!max_points.ok()) return UsageError(kCmd, max_points.status());
  if (!server && (args.Has("timeout") || args.Has("max-attempts") || args.Has("max-backoff")))
    return UsageError(kCmd, "--timeout, --max-attempts and --max-backoff need --server");
  if (!server && HasSecurityOption(args))
    return UsageError(kCmd, "--tls, --tls-* and --auth-token-file need --server");

  const bool quiet = args.Has("quiet");
  const bool timings = args.Has("timings");
  const bool skip_existing = args.Has("skip-existing");
  const bool terminal = !quiet && ProgressBar::StderrIsTerminal();
  const bool batch_bar = terminal && *jobs > 1 && inputs.size() > 1;
  std::mutex mu;  // guards status, stderr lines and the batch bar
  int status = kExitOk;
  ProgressBar overall(batch_bar, absl::StrCat(inputs.size(), " inputs"));
  std::size_t done = 0;

  // Which inputs to run (--skip-existing leaves out those already written).
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (skip_existing && OutputsExist(*plan, i)) {
      if (!quiet) std::fprintf(stderr, "%s: skipped, %s exists\n", inputs[i].c_str(), plan->outputs[i].c_str());
      continue;
    }
    todo.push_back(i);
  }

  auto fail = [&](const std::string& message) {
    std::lock_guard<std::mutex> lock(mu);
    status = Failure(message);
  };
  auto read = [&](std::size_t i, std::uint64_t limit) -> absl::StatusOr<io::PointCloud> {
    absl::StatusOr<io::PointCloud> cloud = io::ReadPointCloud(inputs[i], input_format, nullptr, limit);
    if (!cloud.ok() && cloud.status().code() == absl::StatusCode::kOutOfRange) {
      return absl::OutOfRangeError(absl::StrCat(
          cloud.status().message(), server ? " (--max-points, or the server's limit)" : " (--max-points)"));
    }
    return cloud;
  };
  // Finish writes the result of input i (in the input's coordinates: the
  // origin is already added back) and its labels, and prints the summary
  // line; the same for local and remote runs, from any thread.
  auto finish = [&](std::size_t i, const io::PointCloud& cloud, const absl::StatusOr<Skeleton>& skeleton,
                    double seconds) {
    const std::string& in = inputs[i];
    auto done_one = [&] {
      std::lock_guard<std::mutex> lock(mu);
      overall.UpdateCount(++done, todo.size());
    };
    if (!skeleton.ok()) {
      fail(FileError(in, skeleton.status()));
      return done_one();
    }
    if (absl::Status s = io::WriteSkeleton(plan->outputs[i], *skeleton, plan->formats[i]); !s.ok()) {
      fail(FileError(plan->outputs[i], s));
      return done_one();
    }
    if (labels) {
      if (absl::Status s = io::WritePointLabels(*labels, *skeleton); !s.ok()) {
        fail(FileError(*labels, s));
        return done_one();
      }
    }
    if (labels_ply) {
      if (absl::Status s = io::WriteLabelledCloud(*labels_ply, cloud, skeleton->point_labels); !s.ok()) {
        fail(FileError(*labels_ply, s));
        return done_one();
      }
    }
    if (!quiet) {
      const SkeletonTopology t = ComputeTopology(*skeleton);
      std::string line = absl::StrCat(
          in, ": ", Plural(cloud.size(), "point", "points"), " -> ",
          Plural(skeleton->nodes.size(), "node", "nodes"), ", ",
          Plural(skeleton->edges.size(), "edge", "edges"), ", ",
          Plural(t.cycles, "cycle", "cycles"), ", ", Plural(t.components, "component", "components"),
          absl::StrFormat(", %.2f s", seconds), " -> ", plan->outputs[i]);
      if (timings) absl::StrAppend(&line, "\n  ", Timings(skeleton->stats));
      std::lock_guard<std::mutex> lock(mu);
      overall.Finish();
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    done_one();
  };

  if (server) {
#ifdef OGSKEL_WITH_SERVICE
    const RetryPolicy retry_defaults;
    auto max_attempts = args.GetUint(
        "max-attempts", static_cast<std::uint64_t>(retry_defaults.max_attempts), 0, 1'000'000);
    if (!max_attempts.ok()) return UsageError(kCmd, max_attempts.status());
    auto max_backoff = args.GetDouble(
        "max-backoff", std::chrono::duration<double>(retry_defaults.max_backoff).count(), 0, 3600);
    if (!max_backoff.ok()) return UsageError(kCmd, max_backoff.status());
    ClientOptions client_options;
    ApplySecurityOptions(args, &client_options);
    absl::StatusOr<std::unique_ptr<Client>> client = Client::Create(*server, client_options);
    if (!client.ok()) return UsageError(kCmd, client.status());
    // The server's --max-points, asked before any file is read, so a cloud
    // it would refuse is refused from its header. A server that does not
    // answer now is left to the calls (they retry); the local limit holds.
    std::uint64_t limit = *max_points;
    CallOptions info_call;
    info_call.timeout = std::chrono::milliseconds(
        std::min<long long>(10000, static_cast<long long>(*timeout * 1000)));
    if (absl::StatusOr<ServerInfo> info = (*client)->GetServerInfo(info_call);
        info.ok() && info->max_points > 0) {
      limit = limit == 0 ? info->max_points : std::min(limit, info->max_points);
    }
    // Up to --jobs calls in flight over the one channel; results are written
    // in input order.
    struct InFlight {
      std::size_t index;
      std::unique_ptr<io::PointCloud> cloud;  // read by the call until it ends
      std::unique_ptr<ProgressBar> bar;
      std::chrono::steady_clock::time_point start;
      std::future<absl::StatusOr<Skeleton>> result;
    };
    std::deque<InFlight> flight;
    auto complete_oldest = [&] {
      InFlight f = std::move(flight.front());
      flight.pop_front();
      absl::StatusOr<Skeleton> skeleton = f.result.get();
      if (!skeleton.ok()) skeleton = ExplainRemoteError(skeleton.status());
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - f.start).count();
      if (f.bar) f.bar->Finish();
      finish(f.index, *f.cloud, skeleton, seconds);
    };
    for (std::size_t i : todo) {
      absl::StatusOr<io::PointCloud> cloud = read(i, limit);
      if (!cloud.ok()) {
        fail(FileError(inputs[i], cloud.status()));
        std::lock_guard<std::mutex> lock(mu);
        overall.UpdateCount(++done, todo.size());
        continue;
      }
      InFlight f;
      f.index = i;
      f.cloud = std::make_unique<io::PointCloud>(std::move(*cloud));
      CallOptions call;
      call.timeout = std::chrono::milliseconds(static_cast<long long>(*timeout * 1000));
      call.retry.max_attempts = static_cast<int>(*max_attempts);
      call.retry.max_backoff = std::chrono::milliseconds(static_cast<long long>(*max_backoff * 1000));
      call.client_job_id = fs::path(inputs[i]).filename().string();
      call.origin = f.cloud->origin;
      if (*jobs == 1 && terminal) {
        f.bar = std::make_unique<ProgressBar>(true, call.client_job_id);
        ProgressBar* bar = f.bar.get();
        call.on_progress = [bar](Phase phase, double fraction) { bar->Update(phase, fraction); };
      }
      f.start = std::chrono::steady_clock::now();
      f.result = (*client)->SkeletonizeAsync(f.cloud->view(), options, call);
      flight.push_back(std::move(f));
      if (flight.size() >= *jobs) complete_oldest();
    }
    while (!flight.empty()) complete_oldest();
    overall.Finish();
    return status;
#else
    return Failure("--server: this ogskel was built without the service (OGSKEL_BUILD_SERVICE=OFF)");
#endif
  }

  // Local runs: --jobs threads take the inputs in turn; each run is
  // single-threaded and deterministic, so the files do not depend on N.
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k = next++; k < todo.size(); k = next++) {
      const std::size_t i = todo[k];
      absl::StatusOr<io::PointCloud> cloud = read(i, *max_points);
      if (!cloud.ok()) {
        fail(FileError(inputs[i], cloud.status()));
        std::lock_guard<std::mutex> lock(mu);
        overall.UpdateCount(++done, todo.size());
        continue;
      }
      ProgressBar bar(terminal && *jobs == 1, fs::path(inputs[i]).filename().string());
      RunControl control([&bar](Phase phase, double fraction) { bar.Update(phase, fraction); });
      const auto start = std::chrono::steady_clock::now();
      absl::StatusOr<Skeleton> skeleton = skeletonize(cloud->view(), options, &control);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      bar.Finish();
      if (skeleton.ok()) io::AddOrigin(cloud->origin, &*skeleton);
      finish(i, *cloud, skeleton, seconds);
    }
  };
  const std::size_t threads = std::min<std::size_t>(*jobs, std::max<std::size_t>(1, todo.size()));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  overall.Finish();
  return status;
}

}  // namespace ogskel::cli
