// formats_bench OP N: one file-format operation, N times, for whole-process
// timings with farm-bench (bench/RESULTS.md, "Libraries"):
//   json-write   serialize a 200,000-node skeleton as JSON
//   json-read    parse that JSON back
//   lzf-read     parse a 1M-point PCD binary_compressed cloud (LZF)
//   lzf-write    write it
// Prints one check value so the work cannot be optimised away.
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"

namespace {

ogskel::Skeleton BigSkeleton() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-100, 100);
  ogskel::Skeleton sk;
  sk.nodes.resize(200000);
  for (auto& n : sk.nodes) {
    n.position = {u(rng), u(rng), u(rng)};
    n.weight = std::floor(u(rng) + 200);
    n.radius = u(rng) / 100 + 1;
  }
  for (std::uint32_t i = 1; i < sk.nodes.size(); ++i) sk.edges.push_back({i / 2, i});
  return sk;
}

ogskel::io::PointCloud BigCloud() {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-10, 10);
  ogskel::io::PointCloud c;
  c.xyz.resize(3'000'000);
  for (float& v : c.xyz) v = std::round(u(rng) * 1000) / 1000;  // scanner-like precision
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: formats_bench json-write|json-read|lzf-read|lzf-write N\n");
    return 2;
  }
  const std::string op = argv[1];
  const int n = std::atoi(argv[2]);
  double check = 0;
  using ogskel::io::CloudEncoding;
  using ogskel::io::CloudFormat;
  using ogskel::io::SkeletonFormat;
  if (op == "json-write" || op == "json-read") {
    const ogskel::Skeleton sk = BigSkeleton();
    const std::string text = *ogskel::io::SerializeSkeleton(sk, SkeletonFormat::kJson);
    for (int i = 0; i < n; ++i) {
      if (op == "json-write") {
        check += static_cast<double>(ogskel::io::SerializeSkeleton(sk, SkeletonFormat::kJson)->size());
      } else {
        check += ogskel::io::ParseSkeleton(text, SkeletonFormat::kJson, "b.json")->nodes[7].position[0];
      }
    }
  } else if (op == "lzf-read" || op == "lzf-write") {
    const ogskel::io::PointCloud c = BigCloud();
    const std::string pcd =
        *ogskel::io::SerializePointCloud(c.view(), CloudFormat::kPcd, CloudEncoding::kBinaryCompressed);
    for (int i = 0; i < n; ++i) {
      if (op == "lzf-write") {
        check += static_cast<double>(
            ogskel::io::SerializePointCloud(c.view(), CloudFormat::kPcd, CloudEncoding::kBinaryCompressed)
                ->size());
      } else {
        check += ogskel::io::ParsePointCloud(pcd, CloudFormat::kPcd, "b.pcd")->xyz[5];
      }
    }
  } else {
    std::fprintf(stderr, "unknown op %s\n", op.c_str());
    return 2;
  }
  std::printf("%g\n", check);
  return 0;
}
