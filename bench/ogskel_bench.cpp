// ogskel_bench: one benchmark case per process, one machine-readable line out.
//
//   ogskel_bench synthetic --shape tree --points 1000000 [--k 10] [--repeat 3] [--seed 1]
//   ogskel_bench file PATH [--k N] [--repeat 3]
//   common: [--format json|tsv] [--tsv-header] [--name NAME]
//
// Prints one JSON object (default) or one TSV row to stdout: the case, the
// sizes the core reports (SkeletonStats), the topology of the final skeleton
// (ogskel::ComputeTopology), the time of each phase as the median over the
// repeats (plus min and max of the total), the time to read the file
// (measured around io::ReadPointCloud, also a median: the file is read once
// per repeat) or to generate the synthetic scan (once), and memory:
// peak RSS of the whole process (getrusage ru_maxrss) and per point, and the
// RSS before the first skeletonize() call (the input alone), and the peak
// during the skeletonize() calls alone (the VmHWM mark is reset through
// /proc/self/clear_refs after the input exists; ru_maxrss if that is refused)
// minus that input RSS, per point: what the core itself needs. Single-threaded:
// the core is, and nothing here starts a thread. Errors go to stderr, exit 1;
// usage errors exit 2.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/synthetic/shapes.h"

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Peak resident set size of this process so far, bytes (Linux: ru_maxrss in KiB).
std::uint64_t PeakRssBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;
}

// Current resident set size, bytes (VmRSS of /proc/self/status; 0 if unknown).
std::uint64_t CurrentRssBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024;
  }
  return 0;
}

// Resets the kernel's peak-RSS mark (VmHWM) to the current RSS, so the peak of
// skeletonize() alone can be read afterwards (Linux >= 4.0). False if refused.
bool ResetPeakRss() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

// VmHWM of /proc/self/status, bytes (0 if unknown).
std::uint64_t HighWaterRssBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024;
  }
  return 0;
}

int Usage(const char* problem) {
  std::fprintf(stderr,
               "ogskel_bench: %s\n"
               "Usage: ogskel_bench synthetic --shape tube|ring|y|genus2|tree --points N "
               "[--seed S] [options]\n"
               "       ogskel_bench file PATH [options]\n"
               "Options: --k N (0 = ceil(sqrt(N)), default 0)  --repeat R (default 3)\n"
               "         --name NAME (case name)  --format json|tsv  --tsv-header\n",
               problem);
  return 2;
}

bool ParseU64(const char* text, std::uint64_t* out) {
  if (text == nullptr || *text == '\0' || *text == '-') return false;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (*end != '\0') return false;
  *out = v;
  return true;
}

// A flat record of the results, printed in order.
class Record {
 public:
  void Add(std::string key, std::string text, bool quoted) {
    fields_.push_back({std::move(key), std::move(text), quoted});
  }
  void Str(const std::string& key, const std::string& v) { Add(key, v, true); }
  void U64(const std::string& key, std::uint64_t v) { Add(key, std::to_string(v), false); }
  void F(const std::string& key, double v, const char* fmt = "%.6f") {
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    Add(key, buf, false);
  }

  std::string Json() const {
    std::string out = "{";
    for (std::size_t i = 0; i < fields_.size(); ++i) {
      if (i) out += ", ";
      out += '"' + fields_[i].key + "\": ";
      out += fields_[i].quoted ? Quote(fields_[i].text) : fields_[i].text;
    }
    return out + "}";
  }
  std::string TsvHeader() const {
    std::string out;
    for (std::size_t i = 0; i < fields_.size(); ++i) out += (i ? "\t" : "") + fields_[i].key;
    return out;
  }
  std::string Tsv() const {
    std::string out;
    for (std::size_t i = 0; i < fields_.size(); ++i) out += (i ? "\t" : "") + fields_[i].text;
    return out;
  }

 private:
  struct Field {
    std::string key, text;
    bool quoted;
  };
  static std::string Quote(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        out += buf;
      } else {
        out += c;
      }
    }
    return out + "\"";
  }
  std::vector<Field> fields_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return Usage("missing mode (synthetic or file)");
  const std::string mode = argv[1];
  if (mode == "-h" || mode == "--help") {
    Usage("help");
    return 0;
  }
  if (mode != "synthetic" && mode != "file") return Usage("mode must be synthetic or file");

  std::string path, shape_name, name, format = "json";
  std::uint64_t points = 0, k = 0, repeat = 3, seed = 1;
  bool tsv_header = false;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::uint64_t* out) {
      return i + 1 < argc && ParseU64(argv[++i], out);
    };
    if (arg == "--shape" && i + 1 < argc) {
      shape_name = argv[++i];
    } else if (arg == "--points") {
      if (!value(&points)) return Usage("--points needs a number");
    } else if (arg == "--k") {
      if (!value(&k) || k > (1ull << 31)) return Usage("--k needs a number in 0 .. 2^31");
    } else if (arg == "--repeat") {
      if (!value(&repeat) || repeat == 0 || repeat > 1000) return Usage("--repeat needs 1 .. 1000");
    } else if (arg == "--seed") {
      if (!value(&seed)) return Usage("--seed needs a number");
    } else if (arg == "--name" && i + 1 < argc) {
      name = argv[++i];
    } else if (arg == "--format" && i + 1 < argc) {
      format = argv[++i];
      if (format != "json" && format != "tsv") return Usage("--format must be json or tsv");
    } else if (arg == "--tsv-header") {
      tsv_header = true;
    } else if (mode == "file" && path.empty() && !arg.empty() && arg[0] != '-') {
      path = arg;
    } else {
      return Usage(("unexpected argument '" + arg + "'").c_str());
    }
  }

  ogskel::SkeletonizeOptions options;
  options.octree.max_points_per_leaf = static_cast<std::uint32_t>(k);
  if (absl::Status s = ogskel::ValidateOptions(options); !s.ok())
    return Usage(std::string(s.message()).c_str());

  // The input: generated once, or read once per repeat (the read is timed).
  std::vector<float> xyz;
  std::vector<double> t_read;
  double t_generate = 0;
  std::string case_name;
  if (mode == "synthetic") {
    if (shape_name.empty()) return Usage("missing --shape");
    if (points == 0) return Usage("missing --points N (N >= 1)");
    absl::StatusOr<ogskel::synthetic::Shape> shape = ogskel::synthetic::ParseShape(shape_name);
    if (!shape.ok()) return Usage(std::string(shape.status().message()).c_str());
    ogskel::synthetic::ScanOptions scan_options;
    scan_options.points = points;
    scan_options.seed = seed;
    const auto start = Clock::now();
    ogskel::synthetic::Scan scan = ogskel::synthetic::GenerateScan(*shape, scan_options);
    t_generate = SecondsSince(start);
    xyz = std::move(scan.xyz);
    case_name = name.empty() ? "synthetic_" + shape_name : name;
  } else {
    if (path.empty()) return Usage("missing PATH");
    case_name = name.empty() ? std::filesystem::path(path).filename().string() : name;
  }

  auto read_file = [&]() -> bool {
    const auto start = Clock::now();
    absl::StatusOr<ogskel::io::PointCloud> cloud = ogskel::io::ReadPointCloud(path);
    const double seconds = SecondsSince(start);
    if (!cloud.ok()) {
      std::fprintf(stderr, "ogskel_bench: %s\n", std::string(cloud.status().ToString()).c_str());
      return false;
    }
    t_read.push_back(seconds);
    xyz = std::move(cloud->xyz);
    return true;
  };
  if (mode == "file" && !read_file()) return 1;

  const std::uint64_t rss_input = CurrentRssBytes();
  const bool hwm_reset = ResetPeakRss();
  std::vector<double> t_validate, t_octree, t_graph, t_reduce, t_refine, t_total, t_wall;
  ogskel::Skeleton skeleton;
  for (std::uint64_t r = 0; r < repeat; ++r) {
    if (mode == "file" && r > 0) {
      xyz.clear();
      xyz.shrink_to_fit();
      if (!read_file()) return 1;
    }
    const ogskel::PointCloudView view{xyz.data(), xyz.size() / 3};
    const auto start = Clock::now();
    absl::StatusOr<ogskel::Skeleton> result = ogskel::skeletonize(view, options);
    t_wall.push_back(SecondsSince(start));
    if (!result.ok()) {
      std::fprintf(stderr, "ogskel_bench: %s: %s\n", case_name.c_str(),
                   std::string(result.status().ToString()).c_str());
      return 1;
    }
    skeleton = *std::move(result);
    const ogskel::SkeletonStats& s = skeleton.stats;
    t_validate.push_back(s.seconds_validate);
    t_octree.push_back(s.seconds_octree);
    t_graph.push_back(s.seconds_graph);
    t_reduce.push_back(s.seconds_reduce);
    t_refine.push_back(s.seconds_refine);
    t_total.push_back(s.seconds_total);
  }
  const std::uint64_t peak = PeakRssBytes();
  // Peak while skeletonizing (and re-reading the file), input included.
  const std::uint64_t run_peak = hwm_reset ? std::max(HighWaterRssBytes(), rss_input) : peak;
  const std::uint64_t peak_all = std::max(peak, run_peak);

  const ogskel::SkeletonStats& s = skeleton.stats;
  const ogskel::SkeletonTopology topo = ogskel::ComputeTopology(skeleton);
  const std::uint64_t n = xyz.size() / 3;

  Record rec;
  rec.Str("case", case_name);
  rec.Str("mode", mode);
  rec.Str("input", mode == "file" ? path : shape_name);
  rec.U64("points", n);
  rec.U64("k", s.max_points_per_leaf);
  rec.U64("repeat", repeat);
  rec.U64("stray_points", s.stray_points);
  rec.U64("octree_depth", s.octree_depth);
  rec.U64("leaves", s.leaves);
  rec.U64("graph_vertices", s.graph_vertices);
  rec.U64("graph_edges", s.graph_edges);
  rec.U64("candidate_edges", s.candidate_edges);
  rec.U64("reduced_vertices", s.reduced_vertices);
  rec.U64("reduced_edges", s.reduced_edges);
  rec.U64("skeleton_nodes", skeleton.nodes.size());
  rec.U64("skeleton_edges", skeleton.edges.size());
  rec.U64("components", topo.components);
  rec.U64("cycles", topo.cycles);
  rec.U64("endpoints", topo.endpoints);
  rec.U64("junctions", topo.junctions);
  rec.U64("isolated", topo.isolated);
  rec.F("seconds_generate", t_generate);
  rec.F("seconds_read", Median(t_read));
  rec.F("seconds_validate", Median(t_validate));
  rec.F("seconds_octree", Median(t_octree));
  rec.F("seconds_graph", Median(t_graph));
  rec.F("seconds_reduce", Median(t_reduce));
  rec.F("seconds_refine", Median(t_refine));
  rec.F("seconds_total", Median(t_total));
  rec.F("seconds_total_min", *std::min_element(t_total.begin(), t_total.end()));
  rec.F("seconds_total_max", *std::max_element(t_total.begin(), t_total.end()));
  rec.F("seconds_wall", Median(t_wall));  // around skeletonize(), as a caller sees it
  rec.F("seconds_read_plus_total", Median(t_read) + Median(t_total));
  rec.U64("rss_input_bytes", rss_input);
  rec.U64("peak_rss_bytes", peak_all);
  rec.F("peak_rss_bytes_per_point", n ? static_cast<double>(peak_all) / n : 0, "%.1f");
  rec.U64("run_peak_rss_bytes", run_peak);
  rec.F("core_bytes_per_point",
        n && run_peak > rss_input ? static_cast<double>(run_peak - rss_input) / n : 0, "%.1f");

  if (format == "json") {
    std::printf("%s\n", rec.Json().c_str());
  } else {
    if (tsv_header) std::printf("%s\n", rec.TsvHeader().c_str());
    std::printf("%s\n", rec.Tsv().c_str());
  }
  return 0;
}
