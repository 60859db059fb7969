// consumer CLOUD OUT.json: reads a cloud with the installed readers,
// skeletonizes it and writes the skeleton; prints "nodes N".
#include <cstdio>

#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/local_frame.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  absl::StatusOr<ogskel::io::PointCloud> cloud = ogskel::io::ReadPointCloud(argv[1]);
  if (!cloud.ok()) return std::fprintf(stderr, "%s\n", cloud.status().ToString().c_str()), 1;
  absl::StatusOr<ogskel::Skeleton> sk = ogskel::skeletonize(cloud->view());
  if (!sk.ok()) return std::fprintf(stderr, "%s\n", sk.status().ToString().c_str()), 1;
  ogskel::io::AddOrigin(cloud->origin, &*sk);
  if (!ogskel::io::WriteSkeleton(argv[2], *sk).ok()) return 1;
  std::printf("nodes %zu\n", sk->nodes.size());
  return 0;
}
