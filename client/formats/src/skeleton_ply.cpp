// Skeleton PLY: ascii, `element vertex` (double x y z weight radius) and
// `element edge` (int vertex1 vertex2). The reader takes any PLY encoding and
// property types; weight and radius are optional.
#include <cmath>

#include "common.h"
#include "ply.h"
#include "skeleton_internal.h"

namespace ogskel::io::internal {

std::string SerializeSkeletonPly(const Skeleton& skeleton) {
  std::string out = Cat(
      "ply\nformat ascii 1.0\ncomment ogskel skeleton\nelement vertex ", skeleton.nodes.size(),
      "\nproperty double x\nproperty double y\nproperty double z\nproperty double weight\n"
      "property double radius\nelement edge ",
      skeleton.edges.size(), "\nproperty int vertex1\nproperty int vertex2\nend_header\n");
  for (const SkeletonNode& n : skeleton.nodes) {
    AppendDouble(&out, n.position[0]);
    out += ' ';
    AppendDouble(&out, n.position[1]);
    out += ' ';
    AppendDouble(&out, n.position[2]);
    out += ' ';
    AppendDouble(&out, n.weight);
    out += ' ';
    AppendDouble(&out, n.radius);
    out += '\n';
  }
  for (const auto& e : skeleton.edges) {
    AppendInt(&out, e[0]);
    out += ' ';
    AppendInt(&out, e[1]);
    out += '\n';
  }
  return out;
}

absl::StatusOr<Skeleton> ParseSkeletonPly(std::string_view bytes, std::string_view name) {
  absl::StatusOr<PlyHeader> header = ParsePlyHeader(bytes, name);
  if (!header.ok()) return header.status();
  int v = header->Find("vertex");
  if (v < 0) return Invalid(name, "PLY header has no vertex element");
  const PlyElement& ve = header->elements[static_cast<std::size_t>(v)];
  std::vector<int> vprops;
  for (std::string_view p : {"x", "y", "z"}) {
    int q = ve.Find(p);
    if (q < 0) return Invalid(name, "PLY vertex element has no property ", p);
    vprops.push_back(q);
  }
  int wq = ve.Find("weight"), rq = ve.Find("radius");
  if (wq >= 0) vprops.push_back(wq);
  if (rq >= 0) vprops.push_back(rq);
  int e = header->Find("edge");
  std::vector<int> eprops;
  if (e >= 0) {
    const PlyElement& ee = header->elements[static_cast<std::size_t>(e)];
    for (std::string_view p : {"vertex1", "vertex2"}) {
      int q = ee.Find(p);
      if (q < 0) return Invalid(name, "PLY edge element has no property ", p);
      eprops.push_back(q);
    }
  }
  std::vector<double> vdata, edata;
  PlyBodyReader reader(bytes, *header, name);
  absl::Status s;
  if (e >= 0 && e < v) {
    s = reader.Read(e, eprops, &edata);
    if (s.ok()) s = reader.Read(v, vprops, &vdata);
  } else {
    s = reader.Read(v, vprops, &vdata);
    if (s.ok() && e >= 0) s = reader.Read(e, eprops, &edata);
  }
  if (!s.ok()) return s;
  Skeleton sk;
  const std::size_t k = vprops.size();
  const std::size_t n = vdata.size() / k;
  if (n >= Skeleton::kNoNode) return Invalid(name, "too many vertices for a skeleton");
  sk.nodes.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double* row = vdata.data() + i * k;
    SkeletonNode& node = sk.nodes[i];
    node.position = {row[0], row[1], row[2]};
    std::size_t c = 3;
    if (wq >= 0) node.weight = row[c++];
    if (rq >= 0) node.radius = row[c++];
  }
  sk.edges.resize(edata.size() / 2);
  for (std::size_t i = 0; i < sk.edges.size(); ++i) {
    for (std::size_t j = 0; j < 2; ++j) {
      double x = edata[2 * i + j];
      if (!(x >= 0) || x != std::floor(x) || x >= static_cast<double>(n)) {
        return Invalid(name, "edge ", i, ": vertex", j + 1, " = ", x,
                       " is not the index of one of the ", n, " vertices");
      }
      sk.edges[i][j] = static_cast<std::uint32_t>(x);
    }
  }
  s = NormalizeEdges(&sk, name);
  if (!s.ok()) return s;
  return sk;
}

}  // namespace ogskel::io::internal
