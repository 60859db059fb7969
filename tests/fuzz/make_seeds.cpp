// make_seeds OUT_DIR: writes the generated part of the fuzzers' seed corpora,
// OUT_DIR/<fuzzer>/<seed>, with the project's own writers: small synthetic
// scans in every cloud format and encoding, skeletons of them in every
// skeleton format, LZF streams, and upload streams / responses of the wire
// protocol. The hand-written edge cases live in tests/fuzz/seeds/.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/lzf.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "ogskel/synthetic/shapes.h"
#include "ogskel/v1/convert.h"

namespace {

namespace fs = std::filesystem;
using ogskel::io::CloudEncoding;
using ogskel::io::CloudFormat;
using ogskel::io::SkeletonFormat;

fs::path g_out;

void Write(const std::string& fuzzer, const std::string& name, const std::string& bytes) {
  fs::create_directories(g_out / fuzzer);
  std::ofstream f(g_out / fuzzer / name, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::fprintf(stderr, "make_seeds: cannot write %s\n", (g_out / fuzzer / name).c_str());
    std::exit(1);
  }
}

template <typename T>
T Must(absl::StatusOr<T> v) {
  if (!v.ok()) {
    std::fprintf(stderr, "make_seeds: %s\n", std::string(v.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(v);
}

std::vector<float> Scan(ogskel::synthetic::Shape shape, std::uint64_t points) {
  ogskel::synthetic::ScanOptions o;
  o.points = points;
  o.noise = 0.02;
  o.seed = 7;
  return ogskel::synthetic::GenerateScan(shape, o).xyz;
}

// One upload stream: length-delimited SkeletonizeRequest messages.
class Stream {
 public:
  Stream& Options(std::uint32_t k, bool raw, bool labels, std::uint64_t expected) {
    ogskel::v1::SkeletonizeRequest r;
    r.mutable_options()->set_max_points_per_leaf(k);
    r.mutable_options()->set_raw(raw);
    r.mutable_options()->set_return_labels(labels);
    r.mutable_options()->set_client_job_id("seed");
    r.mutable_options()->set_expected_points(expected);
    return Add(r);
  }
  Stream& Points(const float* xyz, std::size_t count) {
    ogskel::v1::SkeletonizeRequest r;
    ogskel::v1::EncodePoints(xyz, count, r.mutable_points());
    return Add(r);
  }
  Stream& Add(const ogskel::v1::SkeletonizeRequest& r) {
    google::protobuf::io::StringOutputStream raw(&bytes_);
    google::protobuf::io::CodedOutputStream out(&raw);
    out.WriteVarint32(static_cast<std::uint32_t>(r.ByteSizeLong()));
    r.SerializeToCodedStream(&out);
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
    return 2;
  }
  g_out = argv[1];
  using ogskel::synthetic::Shape;

  const std::vector<float> y = Scan(Shape::kY, 150);
  const std::vector<float> ring = Scan(Shape::kRing, 300);
  const ogskel::PointCloudView yv{y.data(), y.size() / 3};
  const float one[3] = {1.5f, -2.25f, 1e-3f};
  const ogskel::PointCloudView single{one, 1};

  struct CloudSeed {
    const char* fuzzer;
    const char* name;
    CloudFormat format;
    CloudEncoding encoding;
  };
  const CloudSeed clouds[] = {
      {"ply_fuzzer", "ascii.ply", CloudFormat::kPly, CloudEncoding::kAscii},
      {"ply_fuzzer", "binary_le.ply", CloudFormat::kPly, CloudEncoding::kBinary},
      {"ply_fuzzer", "binary_be.ply", CloudFormat::kPly, CloudEncoding::kBinaryBigEndian},
      {"xyz_fuzzer", "points.xyz", CloudFormat::kXyz, CloudEncoding::kAscii},
      {"pcd_fuzzer", "ascii.pcd", CloudFormat::kPcd, CloudEncoding::kAscii},
      {"pcd_fuzzer", "binary.pcd", CloudFormat::kPcd, CloudEncoding::kBinary},
      {"pcd_fuzzer", "compressed.pcd", CloudFormat::kPcd, CloudEncoding::kBinaryCompressed},
      {"las_fuzzer", "points.las", CloudFormat::kLas, CloudEncoding::kBinary},
  };
  for (const CloudSeed& s : clouds) {
    const std::string name = s.name;
    Write(s.fuzzer, name, Must(ogskel::io::SerializePointCloud(yv, s.format, s.encoding)));
    Write(s.fuzzer, "one-" + name, Must(ogskel::io::SerializePointCloud(single, s.format, s.encoding)));
    Write(s.fuzzer, "empty-" + name, Must(ogskel::io::SerializePointCloud({}, s.format, s.encoding)));
    // The auto-detecting fuzzer starts from every format.
    Write("cloud_auto_fuzzer", name, Must(ogskel::io::SerializePointCloud(single, s.format, s.encoding)));
  }

  // LZF: the four-byte output size, then the stream (see lzf_fuzzer.cpp).
  const std::string lzf_inputs[] = {"", "abcabcabcabcabcabcabcabc", std::string(300, 'x'),
                                    Must(ogskel::io::SerializePointCloud(single, CloudFormat::kPly))};
  for (std::size_t i = 0; i < std::size(lzf_inputs); ++i) {
    const std::string& raw = lzf_inputs[i];
    std::string seed;
    for (int b = 0; b < 4; ++b) seed.push_back(static_cast<char>((raw.size() >> (8 * b)) & 0xff));
    seed += ogskel::io::LzfCompress(raw);
    Write("lzf_fuzzer", "stream" + std::to_string(i), seed);
  }

  // Skeletons: a cycle (ring) and a junction (Y), as the core makes them.
  ogskel::SkeletonizeOptions opts;
  opts.compute_labels = true;
  const ogskel::Skeleton ring_sk =
      Must(ogskel::skeletonize({ring.data(), ring.size() / 3}, opts));
  const ogskel::Skeleton y_sk = Must(ogskel::skeletonize(yv, opts));
  const struct {
    const char* fuzzer;
    const char* ext;
    SkeletonFormat format;
  } skeletons[] = {{"skeleton_json_fuzzer", "json", SkeletonFormat::kJson},
                   {"skeleton_ply_fuzzer", "ply", SkeletonFormat::kPly},
                   {"skeleton_obj_fuzzer", "obj", SkeletonFormat::kObj},
                   {"skeleton_swc_fuzzer", "swc", SkeletonFormat::kSwc}};
  for (const auto& s : skeletons) {
    const std::string ext = s.ext;
    Write(s.fuzzer, "ring." + ext, Must(ogskel::io::SerializeSkeleton(ring_sk, s.format)));
    Write(s.fuzzer, "y." + ext, Must(ogskel::io::SerializeSkeleton(y_sk, s.format)));
    Write(s.fuzzer, "empty." + ext, Must(ogskel::io::SerializeSkeleton({}, s.format)));
  }

  // Responses as the server sends them.
  for (const auto& [name, sk] : {std::pair{"ring", &ring_sk}, std::pair{"y", &y_sk}}) {
    ogskel::v1::SkeletonizeResponse r;
    ogskel::v1::ToProto(*sk, &r);
    r.set_job_id("seed");
    Write("response_fuzzer", name, r.SerializeAsString());
  }

  // Upload streams: valid ones (one chunk, several chunks, announced size,
  // labels, raw mode, K = 1) and a few that the validation refuses.
  const std::size_t n = y.size() / 3;
  Write("job_fuzzer", "one-chunk", Stream().Options(0, false, false, 0).Points(y.data(), n).bytes());
  Write("job_fuzzer", "chunks-expected",
        Stream().Options(8, false, true, n).Points(y.data(), 50).Points(y.data() + 150, n - 50).bytes());
  Write("job_fuzzer", "raw-k1", Stream().Options(1, true, true, 0).Points(y.data(), 40).bytes());
  Write("job_fuzzer", "single-point", Stream().Options(0, false, false, 1).Points(one, 1).bytes());
  Write("job_fuzzer", "points-first", Stream().Points(one, 1).Options(0, false, false, 0).bytes());
  Write("job_fuzzer", "short-of-expected", Stream().Options(0, false, false, 9).Points(one, 1).bytes());
  return 0;
}
