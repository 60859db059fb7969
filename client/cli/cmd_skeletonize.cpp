// ogskel skeletonize INPUT... : curve skeletons of point-cloud files.
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "commands.h"
#include "common.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "progress.h"
#include "remote_args.h"
#ifdef OGSKEL_WITH_SERVICE
#include "ogskel/client/client.h"
#endif

namespace ogskel::cli {
namespace {

namespace fs = std::filesystem;
constexpr const char* kCmd = "skeletonize";

const char* ExtensionOf(io::SkeletonFormat format) {
  switch (format) {
    case io::SkeletonFormat::kPly: return "ply";
    case io::SkeletonFormat::kObj: return "obj";
    case io::SkeletonFormat::kSwc: return "swc";
    default: return "json";
  }
}

std::string Plural(std::uint64_t n, const char* one, const char* many) {
  return absl::StrCat(n, " ", n == 1 ? one : many);
}

}  // namespace

const char kSkeletonizeHelp[] =
    "Usage: ogskel skeletonize INPUT... [-o OUTPUT|DIR] [options]\n"
    "\n"
    "Computes the Octree-graph curve skeleton of each INPUT point cloud and writes it.\n"
    "Default output: INPUT with its extension replaced by .skeleton.json. With several\n"
    "inputs, -o names a directory (created if missing) that receives\n"
    "DIR/<stem>.skeleton.<ext> for each input.\n"
    "\n"
    "Options:\n"
    "  -o, --output PATH        output file, or directory (several inputs need one)\n"
    "  --format F               json, ply, obj or swc (default: from -o's extension, else json)\n"
    "  --k N                    most points per octree leaf (K); 0 = ceil(sqrt(N)) (default 0)\n"
    "  --raw                    the paper's plain output: no re-centring or clean-up\n"
    "  --labels FILE            write each point's node index (one per line, -1 = none);\n"
    "                           one input only\n"
    "  --input-format F         auto, ply, xyz, pcd or las (default auto)\n"
    "  -q, --quiet              no summary line per file\n"
    "  --server ADDR            run on the ogskel service at ADDR instead of locally:\n"
    "                           host:port, dns:///name:port or ipv4:a:p,b:p (calls are\n"
    "                           spread round-robin over the addresses)\n"
    "  --jobs N                 with --server: inputs in flight at once (default 1)\n"
    "  --timeout S              with --server: deadline per input, seconds, retries\n"
    "                           included (default 600)\n"
    "  --max-attempts N         with --server: attempts per input when the server is busy\n"
    "                           or unreachable; 0 = until --timeout (default 0)\n"
    "  --max-backoff S          with --server: longest wait between attempts, seconds,\n"
    "                           unless the server asks for longer (default 2)\n"
    "  -h, --help               show this help\n"
    "\n"
    "With --server, the connection's security:\n"
    OGSKEL_CLI_SECURITY_HELP
    "\n"
    "After each file a summary line goes to stderr; a progress bar is shown when stderr\n"
    "is a terminal and the run takes more than half a second.\n";

int RunSkeletonize(const std::vector<std::string>& argv) {
  Args args;
  int code = 0;
  std::vector<OptionSpec> specs = {{"output", 'o', true},
                                   {"format", 0, true},
                                   {"k", 0, true},
                                   {"raw", 0, false},
                                   {"labels", 0, true},
                                   {"input-format", 0, true},
                                   {"quiet", 'q', false},
                                   {"server", 0, true},
                                   {"jobs", 0, true},
                                   {"timeout", 0, true},
                                   {"max-attempts", 0, true},
                                   {"max-backoff", 0, true}};
  for (OptionSpec& spec : SecuritySpecs()) specs.push_back(std::move(spec));
  if (!ParseCommandLine(kCmd, specs, argv, &args, &code)) return code;
  if (args.Has("help")) {
    std::fputs(kSkeletonizeHelp, stdout);
    return kExitOk;
  }
  const std::vector<std::string>& inputs = args.positionals();
  if (inputs.empty()) return UsageError(kCmd, "missing INPUT file");

  SkeletonizeOptions options;
  auto k = args.GetUint("k", 0, 0, 1ull << 31);
  if (!k.ok()) return UsageError(kCmd, k.status());
  options.max_points_per_leaf = static_cast<std::uint32_t>(*k);
  options.raw = args.Has("raw");
  const auto labels = args.Value("labels");
  options.compute_labels = labels.has_value();
  if (absl::Status s = ValidateOptions(options); !s.ok()) return UsageError(kCmd, s);

  std::optional<io::SkeletonFormat> format;
  if (auto name = args.Value("format")) {
    auto parsed = io::ParseSkeletonFormat(*name);
    if (!parsed.ok() || *parsed == io::SkeletonFormat::kAuto)
      return UsageError(kCmd, absl::StrCat("unknown --format '", *name,
                                           "' (expected json, ply, obj or swc)"));
    format = *parsed;
  }
  io::CloudFormat input_format = io::CloudFormat::kAuto;
  if (auto name = args.Value("input-format")) {
    auto parsed = io::ParseCloudFormat(*name);
    if (!parsed.ok()) return UsageError(kCmd, parsed.status());
    input_format = *parsed;
  }

  // Where each input goes.
  const auto output = args.Value("output");
  std::vector<std::string> outputs;
  std::vector<io::SkeletonFormat> formats;
  std::error_code ec;
  const bool to_dir = output && (inputs.size() > 1 || fs::is_directory(*output, ec) ||
                                 output->back() == '/');
  if (inputs.size() > 1) {
    if (!output) return UsageError(kCmd, "several inputs need -o DIR");
    if (labels) return UsageError(kCmd, "--labels takes one input only");
  }
  if (to_dir) {
    if (fs::exists(*output, ec) && !fs::is_directory(*output, ec))
      return UsageError(kCmd, absl::StrCat("-o ", *output, ": not a directory (several inputs "
                                                           "need -o DIR)"));
    const io::SkeletonFormat f = format.value_or(io::SkeletonFormat::kJson);
    std::set<std::string> seen;
    for (const std::string& in : inputs) {
      const std::string out = (fs::path(*output) / (fs::path(in).stem().string() + ".skeleton." +
                                                    ExtensionOf(f))).string();
      if (!seen.insert(out).second)
        return UsageError(kCmd, absl::StrCat("two inputs would both write ", out));
      outputs.push_back(out);
      formats.push_back(f);
    }
  } else if (output) {
    io::SkeletonFormat f;
    if (format) {
      f = *format;
    } else {
      auto from_path = io::SkeletonFormatFromPath(*output);
      if (!from_path.ok())
        return UsageError(kCmd, absl::StrCat("cannot tell the skeleton format of '", *output,
                                             "' from its extension; use --format json|ply|obj|swc"));
      f = *from_path;
    }
    outputs.push_back(*output);
    formats.push_back(f);
  } else {
    const io::SkeletonFormat f = format.value_or(io::SkeletonFormat::kJson);
    outputs.push_back(fs::path(inputs[0]).replace_extension(std::string(".skeleton.") + ExtensionOf(f)).string());
    formats.push_back(f);
  }
  if (to_dir && !fs::is_directory(*output, ec)) {
    fs::create_directories(*output, ec);
    if (ec) return Failure(absl::StrCat(*output, ": cannot create directory: ", ec.message()));
  }

  const auto server = args.Value("server");
  auto jobs = args.GetUint("jobs", 1, 1, 1024);
  if (!jobs.ok()) return UsageError(kCmd, jobs.status());
  auto timeout = args.GetDouble("timeout", 600, 0.001, 1e7);
  if (!timeout.ok()) return UsageError(kCmd, timeout.status());
  if (!server && (args.Has("jobs") || args.Has("timeout") || args.Has("max-attempts") ||
                  args.Has("max-backoff")))
    return UsageError(kCmd, "--jobs, --timeout, --max-attempts and --max-backoff need --server");
  if (!server && HasSecurityOption(args))
    return UsageError(kCmd, "--tls, --tls-* and --auth-token-file need --server");

  const bool quiet = args.Has("quiet");
  const bool terminal = !quiet && ProgressBar::StderrIsTerminal();
  int status = kExitOk;

  // Finish writes the result of input i (and its labels) and prints the
  // summary line; the same for local and remote runs.
  auto finish = [&](std::size_t i, std::size_t points, const absl::StatusOr<Skeleton>& skeleton,
                    double seconds) {
    const std::string& in = inputs[i];
    if (!skeleton.ok()) {
      status = Failure(FileError(in, skeleton.status()));
      return;
    }
    if (absl::Status s = io::WriteSkeleton(outputs[i], *skeleton, formats[i]); !s.ok()) {
      status = Failure(FileError(outputs[i], s));
      return;
    }
    if (labels) {
      if (absl::Status s = io::WritePointLabels(*labels, *skeleton); !s.ok()) {
        status = Failure(FileError(*labels, s));
        return;
      }
    }
    if (!quiet) {
      const SkeletonTopology t = ComputeTopology(*skeleton);
      const std::string line = absl::StrCat(
          in, ": ", Plural(points, "point", "points"), " -> ",
          Plural(skeleton->nodes.size(), "node", "nodes"), ", ",
          Plural(skeleton->edges.size(), "edge", "edges"), ", ",
          Plural(t.cycles, "cycle", "cycles"), ", ", Plural(t.components, "component", "components"),
          absl::StrFormat(", %.2f s", seconds), " -> ", outputs[i]);
      std::fprintf(stderr, "%s\n", line.c_str());
    }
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
      finish(f.index, f.cloud->size(), skeleton, seconds);
    };
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto cloud = io::ReadPointCloud(inputs[i], input_format);
      if (!cloud.ok()) {
        status = Failure(FileError(inputs[i], cloud.status()));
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
    return status;
#else
    return Failure("--server: this ogskel was built without the service (OGSKEL_BUILD_SERVICE=OFF)");
#endif
  }

  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string& in = inputs[i];
    absl::StatusOr<io::PointCloud> cloud = io::ReadPointCloud(in, input_format);
    if (!cloud.ok()) {
      status = Failure(FileError(in, cloud.status()));
      continue;
    }
    ProgressBar bar(terminal, fs::path(in).filename().string());
    RunControl control([&bar](Phase phase, double fraction) { bar.Update(phase, fraction); });
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<Skeleton> skeleton = skeletonize(cloud->view(), options, &control);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bar.Finish();
    finish(i, cloud->size(), skeleton, seconds);
  }
  return status;
}

}  // namespace ogskel::cli
