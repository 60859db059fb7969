// ogskel_example SERVER: generates a small cloud (a noisy tube), sends it to
// the ogskel service at SERVER and prints the skeleton's nodes and edges.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "ogskel/client/client.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SERVER (host:port, dns:///name:port, ipv4:a:p,b:p)\n",
                 argv[0]);
    return 2;
  }
  // 5000 points on a cylinder of radius 1 and length 20 along x.
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> along(0, 20), angle(0, 6.2831853f);
  std::vector<float> xyz;
  for (int i = 0; i < 5000; ++i) {
    const float t = angle(rng);
    xyz.insert(xyz.end(), {along(rng), std::cos(t), std::sin(t)});
  }

  auto client = ogskel::Client::Create(argv[1]);
  if (!client.ok()) {
    std::fprintf(stderr, "%s\n", client.status().ToString().c_str());
    return 1;
  }
  ogskel::CallOptions call;
  call.timeout = std::chrono::seconds(60);
  absl::StatusOr<ogskel::Skeleton> skeleton =
      (*client)->Skeletonize({xyz.data(), xyz.size() / 3}, {}, call);
  if (!skeleton.ok()) {
    std::fprintf(stderr, "skeletonize: %s\n", skeleton.status().ToString().c_str());
    return 1;
  }
  std::printf("nodes %zu edges %zu\n", skeleton->nodes.size(), skeleton->edges.size());
  for (std::size_t i = 0; i < skeleton->nodes.size(); ++i) {
    const auto& n = skeleton->nodes[i];
    std::printf("node %zu %.4f %.4f %.4f weight %.0f radius %.4f\n", i, n.position[0],
                n.position[1], n.position[2], n.weight, n.radius);
  }
  for (const auto& e : skeleton->edges) std::printf("edge %u %u\n", e[0], e[1]);
  return 0;
}
