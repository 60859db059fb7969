// Skeleton SWC (neuron morphology): `id type x y z radius parent` per line,
// as NeuroM, MorphIO and navis read it. SWC holds a forest, so the writer
// keeps a BFS spanning forest (from the lowest-index node of each component,
// neighbours in increasing order; one root per component) and lists every
// other edge as a comment `# cycle-edge a b` (SWC ids), which the reader
// turns back into edges. Lines come in BFS order and ids are 1..n in line
// order, so ids ascend and every parent precedes its children; the comment
// `# node-index i1 i2 ...` gives the skeleton's node index of ids 1, 2, ...
// (the index the JSON, PLY and OBJ outputs and `--labels` use), and the
// reader restores that order. Type is 3 (dendrite) on every line: positive
// (MorphIO refuses type <= 0) and never 1 (a soma at each root would be
// several somata). SWC has no weight: it reads back as 0.
#include <algorithm>
#include <cstdint>
#include <unordered_map>

#include "common.h"
#include "skeleton_internal.h"

namespace ogskel::io::internal {

std::string SerializeSkeletonSwc(const Skeleton& skeleton) {
  const std::size_t n = skeleton.nodes.size();
  // CSR adjacency with edge ids, neighbours sorted (edges are sorted by (a, b)).
  std::vector<std::size_t> start(n + 1, 0);
  for (const auto& e : skeleton.edges) {
    ++start[e[0] + 1];
    ++start[e[1] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<std::pair<std::uint32_t, std::size_t>> adj(start[n]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < skeleton.edges.size(); ++k) {
    const auto& e = skeleton.edges[k];
    adj[fill[e[0]]++] = {e[1], k};
    adj[fill[e[1]]++] = {e[0], k};
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(adj.begin() + static_cast<std::ptrdiff_t>(start[i]),
              adj.begin() + static_cast<std::ptrdiff_t>(start[i + 1]));
  }
  std::vector<std::int64_t> parent(n, -1);
  std::vector<bool> seen(n, false), tree_edge(skeleton.edges.size(), false);
  std::vector<std::uint32_t> order;
  order.reserve(n);
  for (std::size_t s = 0; s < n; ++s) {
    if (seen[s]) continue;
    seen[s] = true;
    std::size_t head = order.size();
    order.push_back(static_cast<std::uint32_t>(s));
    while (head < order.size()) {
      std::uint32_t u = order[head++];
      for (std::size_t k = start[u]; k < start[u + 1]; ++k) {
        auto [v, id] = adj[k];
        if (seen[v]) continue;
        seen[v] = true;
        parent[v] = u;
        tree_edge[id] = true;
        order.push_back(v);
      }
    }
  }
  // The SWC id of node u is its rank in BFS order + 1.
  std::vector<std::int64_t> id(n);
  for (std::size_t r = 0; r < n; ++r) id[order[r]] = static_cast<std::int64_t>(r) + 1;
  std::size_t cycle_edges = 0;
  for (bool t : tree_edge) cycle_edges += t ? 0 : 1;
  std::string out = Cat(
      "# ogskel skeleton: ", n, " nodes, ", skeleton.edges.size(), " edges (", cycle_edges,
      " closing cycles, listed as `# cycle-edge a b` below)\n"
      "# id type x y z radius parent; BFS spanning forest, one root (parent -1) per component;\n"
      "# type 3 (dendrite) throughout; node-index: the skeleton's node index of ids 1..n\n"
      "# node-index");
  for (std::uint32_t u : order) {
    out += ' ';
    AppendInt(&out, u);
  }
  out += '\n';
  for (std::uint32_t u : order) {
    const SkeletonNode& node = skeleton.nodes[u];
    AppendInt(&out, id[u]);
    out += " 3 ";
    AppendDouble(&out, node.position[0]);
    out += ' ';
    AppendDouble(&out, node.position[1]);
    out += ' ';
    AppendDouble(&out, node.position[2]);
    out += ' ';
    AppendDouble(&out, node.radius);
    out += ' ';
    AppendInt(&out, parent[u] < 0 ? -1 : id[static_cast<std::size_t>(parent[u])]);
    out += '\n';
  }
  for (std::size_t k = 0; k < skeleton.edges.size(); ++k) {
    if (tree_edge[k]) continue;
    const std::int64_t a = id[skeleton.edges[k][0]], b = id[skeleton.edges[k][1]];
    out += "# cycle-edge ";
    AppendInt(&out, std::min(a, b));
    out += ' ';
    AppendInt(&out, std::max(a, b));
    out += '\n';
  }
  return out;
}

absl::StatusOr<Skeleton> ParseSkeletonSwc(std::string_view bytes, std::string_view name) {
  struct Row {
    std::int64_t id, parent;
    double x, y, z, r;
  };
  std::vector<Row> rows;
  std::vector<std::pair<std::int64_t, std::int64_t>> cycle;
  std::vector<std::int64_t> node_index;  // `# node-index`, when present
  std::string_view rest = bytes;
  std::size_t line_no = 0;
  while (!rest.empty()) {
    std::string_view line = NextLine(rest);
    ++line_no;
    std::string_view t = StripSpace(line);
    if (t.empty()) continue;
    if (t.front() == '#') {
      std::vector<std::string_view> w = SplitWords(t.substr(1));
      if (!w.empty() && w[0] == "cycle-edge") {
        std::int64_t a = 0, b = 0;
        if (w.size() != 3 || !ParseI64(w[1], &a) || !ParseI64(w[2], &b)) {
          return Invalid(name, "line ", line_no, ": expected `# cycle-edge <id> <id>`");
        }
        cycle.emplace_back(a, b);
      } else if (!w.empty() && w[0] == "node-index") {
        node_index.resize(w.size() - 1);
        for (std::size_t k = 1; k < w.size(); ++k) {
          if (!ParseI64(w[k], &node_index[k - 1]) || node_index[k - 1] < 0) {
            return Invalid(name, "line ", line_no, ": bad node index ", Quote(w[k]));
          }
        }
      }
      continue;
    }
    std::vector<std::string_view> w = SplitWords(t);
    if (w.size() < 7) {
      return Invalid(name, "line ", line_no, ": expected `id type x y z radius parent`, got ",
                     w.size(), " columns");
    }
    Row row;
    std::int64_t type = 0;
    if (!ParseI64(w[0], &row.id) || row.id < 0) {
      return Invalid(name, "line ", line_no, ": bad id ", Quote(w[0]));
    }
    if (!ParseI64(w[1], &type)) {
      double dt;
      if (!ParseDouble(w[1], &dt)) return Invalid(name, "line ", line_no, ": bad type ", Quote(w[1]));
    }
    double* dst[4] = {&row.x, &row.y, &row.z, &row.r};
    for (std::size_t a = 0; a < 4; ++a) {
      if (!ParseDouble(w[a + 2], dst[a])) {
        return Invalid(name, "line ", line_no, ": not a number: ", Quote(w[a + 2]));
      }
    }
    if (!ParseI64(w[6], &row.parent)) {
      return Invalid(name, "line ", line_no, ": bad parent ", Quote(w[6]));
    }
    if (rows.size() + 1 >= Skeleton::kNoNode) return Invalid(name, "too many nodes");
    rows.push_back(row);
  }
  // Nodes are numbered in increasing id order; then, when the file has a
  // `# node-index` permutation of 0..n-1 (ogskel's own), node k-th id goes
  // to that index instead.
  const std::size_t n = rows.size();
  std::vector<std::int64_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = rows[i].id;
  std::sort(ids.begin(), ids.end());
  for (std::size_t i = 1; i < n; ++i) {
    if (ids[i] == ids[i - 1]) return Invalid(name, "duplicate SWC id ", ids[i]);
  }
  std::vector<std::int64_t> place;  // rank in id order -> node index
  if (!node_index.empty()) {
    if (node_index.size() != n) {
      return Invalid(name, "`# node-index` lists ", node_index.size(), " nodes, the file has ", n);
    }
    std::vector<bool> used(n, false);
    for (std::int64_t i : node_index) {
      if (i >= static_cast<std::int64_t>(n) || used[static_cast<std::size_t>(i)]) {
        return Invalid(name, "`# node-index` is not a permutation of 0 .. ", n, " - 1");
      }
      used[static_cast<std::size_t>(i)] = true;
    }
    place = std::move(node_index);
  }
  auto index_of = [&](std::int64_t id) -> std::int64_t {
    auto it = std::lower_bound(ids.begin(), ids.end(), id);
    if (it == ids.end() || *it != id) return -1;
    const std::int64_t rank = it - ids.begin();
    return place.empty() ? rank : place[static_cast<std::size_t>(rank)];
  };
  Skeleton sk;
  sk.nodes.resize(n);
  for (const Row& row : rows) {
    std::size_t i = static_cast<std::size_t>(index_of(row.id));
    sk.nodes[i].position = {row.x, row.y, row.z};
    sk.nodes[i].radius = row.r;
    if (row.parent < 0) continue;
    std::int64_t p = index_of(row.parent);
    if (p < 0) return Invalid(name, "SWC node ", row.id, " has parent ", row.parent, " which is not in the file");
    if (static_cast<std::size_t>(p) == i) return Invalid(name, "SWC node ", row.id, " is its own parent");
    sk.edges.push_back({static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(i)});
  }
  for (const auto& [a, b] : cycle) {
    std::int64_t ia = index_of(a), ib = index_of(b);
    if (ia < 0 || ib < 0) {
      return Invalid(name, "cycle-edge ", a, " ", b, " names an id that is not in the file");
    }
    sk.edges.push_back({static_cast<std::uint32_t>(ia), static_cast<std::uint32_t>(ib)});
  }
  absl::Status s = NormalizeEdges(&sk, name);
  if (!s.ok()) return s;
  return sk;
}

}  // namespace ogskel::io::internal
