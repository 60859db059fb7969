// Skeleton OBJ: a header comment, `v x y z` per node and `l a b` per edge
// (1-based). The reader also takes polylines `l a b c ...`, negative
// (relative) indices and `v/vt` pairs; other statements are ignored. OBJ has
// no weight or radius: they read back as 0.
#include <cstdint>

#include "common.h"
#include "skeleton_internal.h"

namespace ogskel::io::internal {

std::string SerializeSkeletonObj(const Skeleton& skeleton) {
  std::string out = Cat("# ogskel skeleton: ", skeleton.nodes.size(), " nodes, ",
                                 skeleton.edges.size(), " edges\n");
  for (const SkeletonNode& n : skeleton.nodes) {
    out += "v ";
    AppendDouble(&out, n.position[0]);
    out += ' ';
    AppendDouble(&out, n.position[1]);
    out += ' ';
    AppendDouble(&out, n.position[2]);
    out += '\n';
  }
  for (const auto& e : skeleton.edges) {
    out += "l ";
    AppendInt(&out, std::int64_t{e[0]} + 1);
    out += ' ';
    AppendInt(&out, std::int64_t{e[1]} + 1);
    out += '\n';
  }
  return out;
}

absl::StatusOr<Skeleton> ParseSkeletonObj(std::string_view bytes, std::string_view name) {
  Skeleton sk;
  std::vector<std::int64_t> ends;  // resolved 0-based indices, pairs
  std::string_view rest = bytes;
  std::size_t line_no = 0;
  while (!rest.empty()) {
    std::string_view line = NextLine(rest);
    ++line_no;
    std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string_view> w = SplitWords(line);
    if (w.empty()) continue;
    if (w[0] == "v") {
      if (w.size() < 4) return Invalid(name, "line ", line_no, ": `v` needs x y z");
      SkeletonNode node;
      for (std::size_t a = 0; a < 3; ++a) {
        if (!ParseDouble(w[a + 1], &node.position[a])) {
          return Invalid(name, "line ", line_no, ": not a number: ", Quote(w[a + 1]));
        }
      }
      if (sk.nodes.size() + 1 >= Skeleton::kNoNode) return Invalid(name, "too many vertices");
      sk.nodes.push_back(node);
    } else if (w[0] == "l") {
      if (w.size() < 3) return Invalid(name, "line ", line_no, ": `l` needs at least two vertices");
      std::int64_t prev = -1;
      for (std::size_t i = 1; i < w.size(); ++i) {
        std::string_view tok = w[i].substr(0, w[i].find('/'));
        std::int64_t idx = 0;
        if (!ParseI64(tok, &idx) || idx == 0) {
          return Invalid(name, "line ", line_no, ": bad vertex index ", Quote(w[i]));
        }
        // Negative: relative to the vertices so far. Positive: 1-based.
        std::int64_t resolved = idx < 0 ? static_cast<std::int64_t>(sk.nodes.size()) + idx : idx - 1;
        if (resolved < 0) {
          return Invalid(name, "line ", line_no, ": vertex index ", idx, " is before the first vertex");
        }
        if (prev >= 0) {
          ends.push_back(prev);
          ends.push_back(resolved);
        }
        prev = resolved;
      }
    }
  }
  const std::int64_t n = static_cast<std::int64_t>(sk.nodes.size());
  sk.edges.resize(ends.size() / 2);
  for (std::size_t i = 0; i < sk.edges.size(); ++i) {
    for (std::size_t j = 0; j < 2; ++j) {
      std::int64_t x = ends[2 * i + j];
      if (x >= n) {
        return Invalid(name, "line segment ", i, " names vertex ", x + 1, " but the file has ", n,
                       " vertices");
      }
      sk.edges[i][j] = static_cast<std::uint32_t>(x);
    }
  }
  absl::Status s = NormalizeEdges(&sk, name);
  if (!s.ok()) return s;
  return sk;
}

}  // namespace ogskel::io::internal
