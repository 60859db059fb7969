#include "ogskel/core/reduction.h"

#include <algorithm>
#include <functional>
#include <queue>

#include "absl/status/status.h"

namespace ogskel {
namespace {

struct Adj {
  std::uint32_t v;
  std::uint8_t label;  // from the owner towards v
};

// Ordered worklist of vertex ids without duplicates.
class Worklist {
 public:
  explicit Worklist(std::size_t n) : queued_(n, 0) {}
  void Push(std::uint32_t v) {
    if (!queued_[v]) {
      queued_[v] = 1;
      heap_.push(v);
    }
  }
  bool Pop(std::uint32_t* v) {
    if (heap_.empty()) return false;
    *v = heap_.top();
    heap_.pop();
    queued_[*v] = 0;
    return true;
  }

 private:
  std::vector<char> queued_;
  std::priority_queue<std::uint32_t, std::vector<std::uint32_t>, std::greater<>> heap_;
};

class Reducer {
 public:
  Reducer(const OctreeGraph& graph, const ReductionOptions& options)
      : options_(options),
        moments_(graph.moments),
        adj_(graph.moments.size()),
        mask_(graph.moments.size(), 0),
        parent_(graph.moments.size()),
        alive_(graph.moments.size(), 1),
        vqueue_(graph.moments.size()),
        equeue_(graph.moments.size()) {

    for (const FaceAdjacency& e : graph.edges) {
      adj_[e.from].push_back({e.to, e.label});
      adj_[e.to].push_back({e.from, static_cast<std::uint8_t>(OppositeLabel(e.label))});
    }
    for (std::uint32_t v = 0; v < adj_.size(); ++v) {
      auto& list = adj_[v];
      std::sort(list.begin(), list.end(), [](const Adj& a, const Adj& b) {
        return a.v != b.v ? a.v < b.v : a.label < b.label;
      });
      // A pair of leaves is listed once, so duplicates cannot occur; keep the
      // rule anyway for hand-built graphs.
      list.erase(std::unique(list.begin(), list.end(),
                             [](const Adj& a, const Adj& b) { return a.v == b.v; }),
                 list.end());
      mask_[v] = MaskOf(list);
      parent_[v] = v;
      vqueue_.Push(v);
      equeue_.Push(v);
    }
  }

  absl::Status Run(RunControl* control) {
    std::uint32_t v;
    std::size_t steps = 0;
    const double total = double(adj_.size());
    for (;;) {
      while (vqueue_.Pop(&v)) {
        if ((++steps % 2048) == 0) {
          if (control && control->cancelled()) return Cancelled();
          if (control) control->Report(Phase::kReduce, std::min(1.0, merges() / total));
        }
        if (alive_[v]) TryVPair(v);
      }
      bool merged = false;
      while (!merged && equeue_.Pop(&v)) {
        if ((++steps % 2048) == 0 && control && control->cancelled()) return Cancelled();
        if (alive_[v]) merged = TryEPair(v);
      }
      if (!merged) break;
    }
    return absl::OkStatus();
  }

  ReducedGraph Result() {
    ReducedGraph out;
    out.e_merges = e_merges_;
    out.v_merges = v_merges_;
    std::vector<std::uint32_t> index(adj_.size(), 0);
    std::uint32_t next = 0;
    for (std::uint32_t v = 0; v < adj_.size(); ++v) {
      if (!alive_[v]) continue;
      index[v] = next++;
      out.moments.push_back(moments_[v]);
    }
    for (std::uint32_t v = 0; v < adj_.size(); ++v) {
      if (!alive_[v]) continue;
      for (const Adj& a : adj_[v]) {
        if (v < a.v) out.edges.push_back({index[v], index[a.v]});
      }
    }
    std::sort(out.edges.begin(), out.edges.end());
    out.vertex_of_input.resize(adj_.size());
    for (std::uint32_t v = 0; v < adj_.size(); ++v) out.vertex_of_input[v] = index[Find(v)];
    return out;
  }

 private:
  static absl::Status Cancelled() {
    return absl::CancelledError("skeletonize cancelled while reducing the graph");
  }
  double merges() const { return double(e_merges_ + v_merges_); }

  static unsigned MaskOf(const std::vector<Adj>& list) {
    unsigned m = 0;
    for (const Adj& a : list) m |= 1u << a.label;
    return m;
  }

  std::uint32_t Find(std::uint32_t v) {
    while (parent_[v] != v) v = parent_[v] = parent_[parent_[v]];
    return v;
  }

  const Adj* EdgeTo(std::uint32_t from, std::uint32_t to) const {
    const auto& list = adj_[from];
    auto it = std::lower_bound(list.begin(), list.end(), to,
                               [](const Adj& a, std::uint32_t v) { return a.v < v; });
    return (it != list.end() && it->v == to) ? &*it : nullptr;
  }

  // Calls fn(neighbour, label) for the edge set of u (+) w, in neighbour
  // order: both lists without u and w, one edge per shared neighbour with the
  // smaller label.
  template <typename Fn>
  void ForMergedEdges(std::uint32_t u, std::uint32_t w, Fn&& fn) const {
    const auto& a = adj_[u];
    const auto& b = adj_[w];
    std::size_t i = 0, j = 0;
    while (i < a.size() || j < b.size()) {
      if (i < a.size() && (a[i].v == u || a[i].v == w)) { ++i; continue; }
      if (j < b.size() && (b[j].v == u || b[j].v == w)) { ++j; continue; }
      if (j == b.size() || (i < a.size() && a[i].v < b[j].v)) {
        fn(a[i].v, a[i].label);
        ++i;
      } else if (i == a.size() || b[j].v < a[i].v) {
        fn(b[j].v, b[j].label);
        ++j;
      } else {
        fn(a[i].v, std::min(a[i].label, b[j].label));
        ++i;
        ++j;
      }
    }
  }

  unsigned MergedMask(std::uint32_t u, std::uint32_t w) const {
    unsigned m = 0;
    ForMergedEdges(u, w, [&](std::uint32_t, std::uint8_t label) { m |= 1u << label; });
    return m;
  }

  bool MergeKeepsDimension(std::uint32_t u, std::uint32_t w) const {
    return Vdim(MergedMask(u, w)) <= std::max(Vdim(mask_[u]), Vdim(mask_[w]));
  }

  // V-pair (paper Sec. 2.2): two neighbours of c reached with the same label,
  // adjacent to each other (see ReductionOptions), whose merge does not raise vdim.
  bool TryVPair(std::uint32_t c) {
    const auto& list = adj_[c];
    for (std::size_t i = 0; i < list.size(); ++i) {
      for (std::size_t j = i + 1; j < list.size(); ++j) {
        if (list[i].label != list[j].label) continue;
        const std::uint32_t u = list[i].v, w = list[j].v;
        if (options_.v_pair_requires_adjacency && EdgeTo(u, w) == nullptr) continue;
        if (!MergeKeepsDimension(u, w)) continue;
        Merge(u, w);
        ++v_merges_;
        return true;
      }
    }
    return false;
  }

  // E-pair (paper Sec. 2.2) with u the vertex of lower vdim: vdr(u) != 0, the
  // u->w label is not along a primary direction of u, and the merge does not
  // raise vdim.
  bool TryEPair(std::uint32_t u) {
    const unsigned mu = mask_[u];
    if (VdrIsZero(mu)) return false;
    if (options_.e_pair_requires_primary &&
        !(IsPrimaryAxis(mu, 0) || IsPrimaryAxis(mu, 1) || IsPrimaryAxis(mu, 2))) {
      return false;
    }
    const int min_edges = options_.e_pair_min_edges;
    if (min_edges > 0 && int(adj_[u].size()) < min_edges) return false;
    for (const Adj& a : adj_[u]) {
      const std::uint32_t w = a.v;
      if (Vdim(mu) > Vdim(mask_[w])) continue;
      if (IsPrimaryAxis(mu, LabelAxis(a.label))) continue;
      if (min_edges > 0 && int(adj_[w].size()) < min_edges) continue;
      if (!MergeKeepsDimension(u, w)) continue;
      Merge(u, w);
      ++e_merges_;
      return true;
    }
    return false;
  }

  void Merge(std::uint32_t u, std::uint32_t w) {
    const std::uint32_t keep = std::min(u, w), gone = std::max(u, w);
    std::vector<Adj> merged;
    merged.reserve(adj_[u].size() + adj_[w].size());
    ForMergedEdges(u, w, [&](std::uint32_t v, std::uint8_t label) { merged.push_back({v, label}); });
    moments_[keep] = CellMoments::Merge(moments_[keep], moments_[gone]);
    parent_[gone] = keep;

    alive_[gone] = 0;
    adj_[gone].clear();
    adj_[gone].shrink_to_fit();
    // Rewire every neighbour: drop its edges to u and w, add one to keep with
    // the label opposite to the one keep now holds towards it.
    for (const Adj& e : merged) {
      auto& list = adj_[e.v];
      list.erase(std::remove_if(list.begin(), list.end(),
                                [&](const Adj& a) { return a.v == u || a.v == w; }),
                 list.end());
      Adj back{keep, static_cast<std::uint8_t>(OppositeLabel(e.label))};
      list.insert(std::lower_bound(list.begin(), list.end(), keep,
                                   [](const Adj& a, std::uint32_t v) { return a.v < v; }),
                  back);
      mask_[e.v] = MaskOf(list);
    }
    adj_[keep] = std::move(merged);
    mask_[keep] = MaskOf(adj_[keep]);
    // Everything within two steps may have gained or lost a pair.
    vqueue_.Push(keep);
    equeue_.Push(keep);
    for (const Adj& e : adj_[keep]) {
      vqueue_.Push(e.v);
      equeue_.Push(e.v);
      for (const Adj& f : adj_[e.v]) {
        vqueue_.Push(f.v);
        equeue_.Push(f.v);
      }
    }
  }

  ReductionOptions options_;
  std::vector<CellMoments> moments_;
  std::vector<std::vector<Adj>> adj_;
  std::vector<unsigned> mask_;
  std::vector<std::uint32_t> parent_;
  std::vector<char> alive_;
  Worklist vqueue_, equeue_;
  std::uint64_t e_merges_ = 0, v_merges_ = 0;
};

}  // namespace

absl::StatusOr<ReducedGraph> ReduceGraph(const OctreeGraph& graph,
                                         const ReductionOptions& options,
                                         RunControl* control) {
  Reducer reducer(graph, options);
  if (absl::Status s = reducer.Run(control); !s.ok()) return s;
  return reducer.Result();
}

}  // namespace ogskel
