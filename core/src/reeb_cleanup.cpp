#include "ogskel/core/reeb_cleanup.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <queue>
#include <tuple>
#include <numbers>
#include <optional>
#include <set>

#include "absl/status/status.h"
#include "geometry.h"
#include "kd_tree.h"
#include "union_find.h"
#include "sample_geometry.h"
#include "surface_sides.h"
#include "winding.h"

namespace ogskel {
namespace {

using geometry::Vec3;
using namespace sample_geometry;
constexpr std::uint32_t kNone = ReebGraph::kNone;

absl::Status Cancelled() {
  return absl::CancelledError("skeletonize cancelled while cleaning up the skeleton");
}

std::vector<std::uint32_t> Lower(const ReebGraph& r, std::uint32_t v) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t u : r.neighbors(v)) {
    if (r.level(u) < r.level(v)) out.push_back(u);
  }
  return out;
}
std::vector<std::uint32_t> Upper(const ReebGraph& r, std::uint32_t v) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t u : r.neighbors(v)) {
    if (r.level(u) > r.level(v)) out.push_back(u);
  }
  return out;
}

std::vector<std::uint32_t> NodeOfSample(const ReebGraph& r, std::size_t samples) {
  std::vector<std::uint32_t> node_of(samples, kNone);
  for (std::uint32_t v : r.Nodes()) {
    for (std::uint32_t s : r.members(v)) node_of[s] = v;
  }
  return node_of;
}

// The two branches of a loop below its top: path a .. b splits at its lowest
// node (the first of equals).
struct Branches {
  std::uint32_t split = kNone;
  std::vector<std::uint32_t> a, b;  // from the split upwards, split excluded
};
Branches SplitPath(const ReebGraph& r, const std::vector<std::uint32_t>& path) {
  Branches out;
  std::size_t k = 0;
  for (std::size_t t = 1; t < path.size(); ++t) {
    if (r.level(path[t]) < r.level(path[k])) k = t;
  }
  out.split = path[k];
  for (std::size_t t = k; t-- > 0;) out.a.push_back(path[t]);
  for (std::size_t t = k + 1; t < path.size(); ++t) out.b.push_back(path[t]);
  return out;
}

// ---- SplitKisses ----

// Two touching tubes' axes are at least this many times the sum of their
// radii apart (side by side: about 1; crossing: 0).
constexpr double kKissAxisGap = 0.6;

// A chain's samples split between two tubes: per chain piece, the samples of
// each tube.
using ChainHalves = std::vector<std::array<std::vector<std::uint32_t>, 2>>;

// Each sample of the chain goes to the tube (lower end a or b) that reaches it
// first along the neighbour graph, piece after piece from the bottom: a
// multi-source Dijkstra from the samples of a and b over the edges within
// each piece, seeded by the edges from the piece below. Where the tubes'
// axes bend, a straight axis through the chain's ends runs through the other
// tube, but each tube's surface still leads along itself up to the contact.
// Samples reached by neither go with a's tube. *first_leads_to_c: a's tube
// has more edges into c than into d at the top.
ChainHalves GrowTubes(const WorkingPoints& points, const NeighborGraph& graph, const ReebGraph& r,
                      const std::vector<std::uint32_t>& chain, std::uint32_t a, std::uint32_t b,
                      std::uint32_t c, std::uint32_t d, bool* first_leads_to_c) {
  constexpr signed char kUnset = -1;
  std::vector<signed char> tube(points.size(), kUnset);
  std::vector<char> in_piece(points.size(), 0);
  for (std::uint32_t s : r.members(a)) tube[s] = 0;
  for (std::uint32_t s : r.members(b)) tube[s] = 1;
  ChainHalves out;
  using Front = std::tuple<double, std::uint32_t, signed char>;  // distance, sample, tube
  for (std::uint32_t z : chain) {
    for (std::uint32_t s : r.members(z)) in_piece[s] = 1;
    std::priority_queue<Front, std::vector<Front>, std::greater<Front>> front;
    for (std::uint32_t s : r.members(z)) {
      for (std::uint32_t e = graph.offset[s]; e < graph.offset[s + 1]; ++e) {
        const std::uint32_t u = graph.neighbor[e];
        if (!in_piece[u] && tube[u] != kUnset) front.push({graph.length[e], s, tube[u]});
      }
    }
    while (!front.empty()) {
      const auto [dist, s, t] = front.top();
      front.pop();
      if (tube[s] != kUnset) continue;
      tube[s] = t;
      for (std::uint32_t e = graph.offset[s]; e < graph.offset[s + 1]; ++e) {
        const std::uint32_t u = graph.neighbor[e];
        if (in_piece[u] && tube[u] == kUnset) front.push({dist + graph.length[e], u, t});
      }
    }
    std::array<std::vector<std::uint32_t>, 2> h;
    for (std::uint32_t s : r.members(z)) {
      if (tube[s] == kUnset) tube[s] = 0;
      in_piece[s] = 0;
      h[tube[s]].push_back(s);
    }
    out.push_back(std::move(h));
  }
  std::vector<signed char> top(points.size(), kUnset);
  for (std::uint32_t s : r.members(c)) top[s] = 0;
  for (std::uint32_t s : r.members(d)) top[s] = 1;
  std::size_t to[2] = {0, 0};
  for (std::uint32_t s : out.back()[0]) {
    for (std::uint32_t e = graph.offset[s]; e < graph.offset[s + 1]; ++e) {
      const signed char t = top[graph.neighbor[e]];
      if (t != kUnset) ++to[t];
    }
  }
  *first_leads_to_c = to[0] >= to[1];
  return out;
}

// One attempt; true when a chain was split.
bool SplitOneKiss(const WorkingPoints& points, const NeighborGraph& graph, const KissOptions& o,
                  ReebGraph& r) {
  auto cen = [&](std::uint32_t v) { return Centroid(points, r.members(v)); };
  for (const ReebGraph::Loop& loop : r.FindLoops()) {
    const std::uint32_t v = loop.top;
    const std::vector<std::uint32_t> downs = Lower(r, v);
    if (downs.size() != 2) continue;
    // The chain of touching pieces: from the top upwards while it neither
    // branches nor merges.
    std::vector<std::uint32_t> chain{v};
    bool simple = true;
    for (std::uint32_t x = v;;) {
      const std::vector<std::uint32_t> ups = Upper(r, x);
      if (x != v && Lower(r, x).size() != 1) {
        simple = false;
        break;
      }
      if (ups.size() != 1) break;
      x = ups[0];
      chain.push_back(x);
      if (chain.size() > static_cast<std::size_t>(o.max_chain)) {
        simple = false;
        break;
      }
    }
    std::vector<std::uint32_t> ups = Upper(r, chain.back());
    if (!simple || ups.size() != 2) continue;
    double pinch = 1;
    for (std::uint32_t z : chain) pinch = std::min(pinch, CentroidGapRatio(points, r.members(z)));
    if (pinch >= o.pinch_ratio) continue;
    // Split the chain between the tubes, and pair the lower ends with the
    // upper ones: of three splits, the one with the more coherent halves
    // (the least pinched half, CentroidGapRatio). Two assign each sample to
    // the nearer of two straight axes (a-c and b-d, or crossed: a-d and b-c);
    // the third grows each lower tube into the chain (GrowTubes), which
    // follows tubes that bend where they touch (the camel's front legs, from
    // the chest to the knees).
    std::uint32_t a = downs[0], b = downs[1], c = ups[0], d = ups[1];
    const Vec3 ca = cen(a), cb = cen(b);
    Vec3 cc = cen(c), cd = cen(d);
    // The least coherent half, 0 when a half has fewer than 8 samples.
    auto coherence = [&](const ChainHalves& halves) {
      double worst = 1;
      for (const auto& h : halves) {
        if (h[0].size() < 8 || h[1].size() < 8) return 0.0;
        worst = std::min({worst, CentroidGapRatio(points, h[0]), CentroidGapRatio(points, h[1])});
      }
      return worst;
    };
    auto split = [&](const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
      ChainHalves out;
      for (std::uint32_t z : chain) {
        std::array<std::vector<std::uint32_t>, 2> h;
        for (std::uint32_t smp : r.members(z)) {
          const Vec3& p = points.position[smp];
          h[LineDistance(p, a0, a1) <= LineDistance(p, b0, b1) ? 0 : 1].push_back(smp);
        }
        out.push_back(std::move(h));
      }
      return out;
    };
    ChainHalves halves = split(ca, cc, cb, cd);
    double worst_half = coherence(halves);
    // A candidate replaces the best so far when it is more coherent; with
    // `swapped`, its first half leads to d, not c.
    auto consider = [&](ChainHalves candidate, bool swapped) {
      const double w = coherence(candidate);
      if (!(w > worst_half)) return;
      if (swapped) {
        std::swap(c, d);
        std::swap(cc, cd);
      }
      halves = std::move(candidate);
      worst_half = w;
    };
    consider(split(ca, cd, cb, cc), true);
    bool first_leads_to_c = true;
    ChainHalves grown = GrowTubes(points, graph, r, chain, a, b, c, d, &first_leads_to_c);
    consider(std::move(grown), !first_leads_to_c);
    if (worst_half < std::max(o.half_ratio, 1.1 * pinch)) continue;
    // Touching tubes pass by each other: their axes stay about the sum of
    // their radii apart. Tubes whose axes cross (a window frame's crossing)
    // are fused, not touching.
    if (SegmentDistance(ca, cc, cb, cd) <
        kKissAxisGap * (Spread(points, r.members(a)) + Spread(points, r.members(b)))) {
      continue;
    }
    // Other neighbours of the chain keep an edge to the halves they touch.
    std::set<std::uint32_t> others;
    for (std::uint32_t z : chain) others.insert(r.neighbors(z).begin(), r.neighbors(z).end());
    for (std::uint32_t x : {a, b, c, d}) others.erase(x);
    for (std::uint32_t z : chain) others.erase(z);
    std::array<std::uint32_t, 2> prev{a, b};
    std::vector<std::uint32_t> created;
    for (std::size_t t = 0; t < chain.size(); ++t) {
      const std::int64_t level = r.level(chain[t]);
      r.Remove(chain[t], kNone);
      for (int side = 0; side < 2; ++side) {
        const std::uint32_t id = r.AddNode(std::move(halves[t][side]), level);
        r.AddEdge(prev[side], id);
        prev[side] = id;
        created.push_back(id);
      }
    }
    r.AddEdge(prev[0], c);
    r.AddEdge(prev[1], d);
    if (!others.empty()) {
      const std::vector<std::uint32_t> node_of = NodeOfSample(r, points.size());
      for (std::uint32_t id : created) {
        std::set<std::uint32_t> touched;
        for (std::uint32_t s : r.members(id)) {
          for (std::uint32_t e = graph.offset[s]; e < graph.offset[s + 1]; ++e) {
            const std::uint32_t u = node_of[graph.neighbor[e]];
            if (u != kNone && others.count(u)) touched.insert(u);
          }
        }
        for (std::uint32_t u : touched) r.AddEdge(id, u);
      }
    }
    return true;
  }
  return false;
}

// ---- SimplifyLoops ----

}  // namespace

absl::Status SplitKisses(const WorkingPoints& points, const NeighborGraph& graph,
                         const KissOptions& options, ReebGraph* reeb, RunControl* control) {
  if (!options.enabled) return absl::OkStatus();
  // Each split removes one loop, so the number of loops bounds the work.
  for (std::size_t round = reeb->FindLoops().size(); round > 0; --round) {
    if (control && control->cancelled()) return Cancelled();
    if (!SplitOneKiss(points, graph, options, *reeb)) break;
  }
  return absl::OkStatus();
}


// The merged branches of a spurious loop must have their centroid at least
// this far (CentroidGapRatio) from their samples: 1 for a ring, 0.4 for a
// half ring, near 0 for two tubes side by side.
constexpr double kCoherentGap = 0.3;
// A scan is one-sided when the winding number inside it (SimplifyLoops'
// `closed`) is below this. realmesh's scans at seeds 5000, 7000 and 9000 that
// reach SimplifyLoops: one view 0.41-0.81 (median 0.72), closed ones
// 0.93-1 (0.93-0.99 sparse, 0.97-1 with holes); two opposite views 0.72-0.98
// (bench/realmesh_more.py). 0.85 lies in the gap between the first two. At
// 0.75, the middle of 0.5 and 1, a third of the one-view scans were judged
// closed: the one-sided camel's and bear's spurious loops then stayed in 10
// of realmesh's twelve samplings (three seeds x four slab phases) and went at
// 0.85, with no case lost (bench/RESULTS.md).
constexpr double kOneSided = 0.85;
// There, a tunnel must be this many times wider than its branches' radius.
constexpr double kOneSidedWidth = 2.0;
// A scan is closed when the winding number inside it is at least this (the
// suites' closed scans: 0.93-1; their one-sided ones: 0.41-0.81).
constexpr double kClosedScan = 0.9;

// How much pieces a and b (centroids ca, cb) face each other: the least,
// over the two, of the mean inward normal's component towards the other's
// centroid. An arc's normals add up towards its centre of curvature (a half
// ring: 2 / pi), a whole ring's cancel (0).
double Facing(const std::vector<Vec3>& inward, const std::vector<std::uint32_t>& a, const Vec3& ca,
              const std::vector<std::uint32_t>& b, const Vec3& cb) {
  const Vec3 ab = geometry::Sub(cb, ca);
  const double length = geometry::Norm(ab);
  if (length == 0 || a.empty() || b.empty()) return 0;
  auto towards = [&](const std::vector<std::uint32_t>& piece, double sign) {
    double sum = 0;
    for (std::uint32_t s : piece) sum += sign * geometry::Dot(inward[s], ab);
    return sum / (length * static_cast<double>(piece.size()));
  };
  return std::min(towards(a, 1), towards(b, -1));
}

// The length of a piece's mean inward normal: 0 for a whole ring, whose
// normals cancel, 2 / pi for a half ring, 1 for a flat patch.
double MeanInwardLength(const std::vector<Vec3>& inward, const std::vector<std::uint32_t>& piece) {
  Vec3 sum{0, 0, 0};
  for (std::uint32_t s : piece) sum = geometry::Add(sum, inward[s]);
  return piece.empty() ? 0 : geometry::Norm(sum) / static_cast<double>(piece.size());
}
// A piece is a tube's cross-section when it is more than half a ring: its
// mean inward normal is shorter than a half ring's.
constexpr double kHalfRingInward = 2 / std::numbers::pi;
bool IsCrossSection(const std::vector<Vec3>& inward, const std::vector<std::uint32_t>& piece) {
  return MeanInwardLength(inward, piece) < kHalfRingInward;
}

// How closed the scan is: the median winding number at piece centroids
// (inside the shape) is about 1 for a closed scan and 0.5 for a one-sided
// one; "inside" is judged relative to it.
double ClosedShare(const WorkingPoints& points, const ReebGraph& r, const WindingNumber& winding) {
  const std::vector<std::uint32_t> nodes = r.Nodes();
  std::vector<double> w;
  const std::size_t step = std::max<std::size_t>(1, nodes.size() / 64);
  for (std::size_t t = 0; t < nodes.size(); t += step) {
    w.push_back(winding.At(Centroid(points, r.members(nodes[t]))));
  }
  return ClampedMedian(std::move(w));
}

// The least winding number along the middle of the segment c0 .. c1 (from
// 0.2 to 0.8 of the way): inside the shape all along it when this is high.
double LeastWindingBetween(const WindingNumber& winding, const Vec3& c0, const Vec3& c1) {
  double inside = std::numeric_limits<double>::infinity();
  for (int t = 0; t <= 6; ++t) {
    const double f = 0.2 + 0.1 * t;
    inside = std::min(inside, winding.At(geometry::Add(c0, geometry::Scale(geometry::Sub(c1, c0), f))));
  }
  return inside;
}

// Gaps are judged against the local spacing: sampling is sparser near a
// scan's boundary (a one-sided view's silhouette), and so are its gaps. The
// median spacing of the two pieces' samples, at least the scan's.
double LocalSpacing(const NeighborGraph& graph, const std::vector<std::uint32_t>& a,
                    const std::vector<std::uint32_t>& b) {
  std::vector<double> sp;
  for (const std::vector<std::uint32_t>* piece : {&a, &b}) {
    for (std::uint32_t smp : *piece) sp.push_back(graph.spacing[smp]);
  }
  if (sp.empty()) return graph.median_spacing;
  std::nth_element(sp.begin(), sp.begin() + sp.size() / 2, sp.end());
  return std::max(graph.median_spacing, sp[sp.size() / 2]);
}

absl::Status SimplifyLoops(const WorkingPoints& points, const NeighborGraph& graph,
                           const LoopOptions& options, ReebGraph* reeb, RunControl* control,
                           SurfaceSides* sides) {
  ReebGraph& r = *reeb;
  if (r.FindLoops().empty()) return absl::OkStatus();
  std::optional<SurfaceSides> own;
  if (!sides) sides = &own.emplace(points, graph);
  const std::vector<Vec3>& inward = sides->Inward(r);
  const WindingNumber& winding = sides->Winding(r);
  const double closed = ClosedShare(points, r, winding);
  // Loops judged real, by their path and the sizes of its nodes (a merge
  // elsewhere leaves them as they were; one that touches them changes a size).
  std::set<std::vector<std::uint64_t>> kept;
  std::vector<std::uint32_t> node_of;  // sample -> node, rebuilt after merges
  for (bool changed = true; changed;) {
    changed = false;
    for (const ReebGraph::Loop& loop : r.FindLoops()) {
      if (control && control->cancelled()) return Cancelled();
      const std::vector<std::uint32_t> path = r.LoopPath(loop);
      if (path.empty()) continue;
      std::vector<std::uint64_t> key{loop.top, r.members(loop.top).size()};
      for (std::uint32_t x : path) key.insert(key.end(), {x, r.members(x).size()});
      if (kept.count(key)) continue;
      const Branches br = SplitPath(r, path);
      std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // same level, one per branch
      for (std::uint32_t x : br.a) {
        for (std::uint32_t y : br.b) {
          if (r.level(x) == r.level(y)) pairs.push_back({x, y});
        }
      }
      // The widest gap between the branches at one level.
      double width = 0;
      std::pair<std::uint32_t, std::uint32_t> widest{kNone, kNone};
      for (const auto& [x, y] : pairs) {
        const double d = MinDistance(points, r.members(x), r.members(y));
        if (d > width) {
          width = d;
          widest = {x, y};
        }
      }
      const double local = widest.first == kNone
                               ? graph.median_spacing
                               : LocalSpacing(graph, r.members(widest.first), r.members(widest.second));
      bool spurious = width < options.min_width * local;
      // A gap between two scraps is no tunnel's: each branch of a tunnel is a
      // tube, whose pieces are whole cross-sections. Nor is a loop one of
      // whose branches is scraps all along (a thread of samples where the
      // scan thins out: the camel's legs under a tenfold density gradient in
      // bench/realmesh_more.py).
      if (!spurious && widest.first != kNone) {
        spurious = r.members(widest.first).size() < kCrossSectionSamples &&
                   r.members(widest.second).size() < kCrossSectionSamples;
      }
      if (!spurious) {
        auto all_scraps = [&](const std::vector<std::uint32_t>& branch) {
          return !branch.empty() && std::all_of(branch.begin(), branch.end(), [&](std::uint32_t x) {
            return r.members(x).size() < kCrossSectionSamples;
          });
        };
        spurious = all_scraps(br.a) || all_scraps(br.b);
      }
      // In a one-sided scan every part of the surface has holes where it faces
      // away, and the winding number cannot tell them from tunnels (both are
      // open on the far side): there a loop must be wider than its branches.
      if (!spurious && closed < kOneSided && widest.first != kNone) {
        const double radius = std::max(Spread(points, r.members(widest.first)), Spread(points, r.members(widest.second)));
        spurious = width < kOneSidedWidth * radius;
      }
      // The widest pair's centroids, for the winding and facing tests.
      Vec3 c0{0, 0, 0}, c1{0, 0, 0};
      if (widest.first != kNone) {
        c0 = Centroid(points, r.members(widest.first));
        c1 = Centroid(points, r.members(widest.second));
      }
      if (!spurious && widest.first != kNone) {
        spurious = LeastWindingBetween(winding, c0, c1) > options.inside_winding * closed;
      }
      // A hole in a closed scan's surface that cuts a cross-section into two
      // arcs, too wide for the winding number to see (the segment between
      // them looks out through the hole): the arcs face each other, while a
      // tunnel's branches are whole cross-sections. One-sided views are left
      // out: all their arcs are open, and under noise a tunnel's can face
      // each other too (a genus-2 scan in bench/topology_eval).
      if (!spurious && widest.first != kNone && closed >= kClosedScan) {
        spurious = Facing(inward, r.members(widest.first), c0, r.members(widest.second), c1) >
                   options.facing_arcs;
      }
      // The same when the arcs do not face each other: where a band of the
      // surface is missing across the shape (two scanner views leave one
      // between them), a level's curve around the body is cut into arcs that
      // can lie far apart, with the outside between them. A tunnel's branches
      // are whole cross-sections, at least at the levels where the scan has
      // not lost part of them (a hole cuts a branch at a few levels only: at
      // the widest pair alone, bench/topology_eval's genus-2 shape and window
      // frame with holes lost loops). So a loop with no level where both
      // branches are more than half a ring goes round an opening. Closed
      // scans only, as above: in a one-sided view every piece is an arc.
      if (!spurious && options.whole_branches && widest.first != kNone && closed >= kClosedScan) {
        spurious = std::none_of(pairs.begin(), pairs.end(), [&](const auto& pair) {
          return IsCrossSection(inward, r.members(pair.first)) && IsCrossSection(inward, r.members(pair.second));
        });
      }
      if (!spurious) {
        kept.insert(std::move(key));
        continue;
      }
      bool coherent = true;
      if (widest.first != kNone) {
        std::vector<std::uint32_t> both = r.members(widest.first);
        both.insert(both.end(), r.members(widest.second).begin(), r.members(widest.second).end());
        // One cross-section: a circle fits it, and its centroid is not at a
        // contact between two (CentroidGapRatio, as for kisses).
        coherent = CircleResidual(points, both) < options.coherence_residual &&
                   CentroidGapRatio(points, both) >= kCoherentGap;
      }
      if (!coherent) {
        // Not one cross-section (two tubes side by side): cut the loop where
        // its pieces share the fewest neighbour-graph edges instead.
        std::vector<std::uint32_t> cycle = path;
        cycle.push_back(loop.top);
        if (node_of.empty()) node_of = NodeOfSample(r, points.size());
        std::uint32_t cut_a = kNone, cut_b = kNone;
        std::size_t fewest = std::numeric_limits<std::size_t>::max();
        for (std::size_t t = 0; t < cycle.size(); ++t) {
          const std::uint32_t x = cycle[t], y = cycle[(t + 1) % cycle.size()];
          std::size_t shared = 0;
          for (std::uint32_t smp : r.members(x)) {
            for (std::uint32_t e = graph.offset[smp]; e < graph.offset[smp + 1]; ++e) {
              shared += node_of[graph.neighbor[e]] == y;
            }
          }
          if (shared < fewest) {
            fewest = shared;
            cut_a = x;
            cut_b = y;
          }
        }
        r.RemoveEdge(cut_a, cut_b);
        changed = true;
        break;
      }
      node_of.clear();  // merges below change it
      if (pairs.empty()) {
        for (std::uint32_t x : path) {
          if (x != br.split) r.Merge(loop.top, x);
        }
      } else {
        for (const auto& [x, y] : pairs) {
          if (r.alive(x) && r.alive(y)) r.Merge(std::min(x, y), std::max(x, y));
        }
      }
      changed = true;
      break;
    }
  }
  return absl::OkStatus();
}

namespace {

// The parts of piece v's samples in each half of its slab: connected
// components of the neighbour graph within the half, largest first (ties: in
// the order of their first sample among v's members). `upper_half`: per
// sample, whether it lies in the half of its slab farther from the source.
using HalfSlabParts = std::array<std::vector<std::vector<std::uint32_t>>, 2>;  // [0] lower half, [1] upper
HalfSlabParts SplitByHalves(const NeighborGraph& graph, const ReebGraph& r, std::uint32_t v,
                            const std::vector<char>& upper_half, const std::vector<std::uint32_t>& node_of,
                            std::vector<char>& seen) {
  HalfSlabParts out;
  for (std::uint32_t start : r.members(v)) {
    if (seen[start]) continue;
    const char half = upper_half[start];
    std::vector<std::uint32_t> part{start};
    seen[start] = 1;
    for (std::size_t head = 0; head < part.size(); ++head) {
      const std::uint32_t x = part[head];
      for (std::uint32_t e = graph.offset[x]; e < graph.offset[x + 1]; ++e) {
        const std::uint32_t y = graph.neighbor[e];
        if (node_of[y] == v && !seen[y] && upper_half[y] == half) {
          seen[y] = 1;
          part.push_back(y);
        }
      }
    }
    out[half].push_back(std::move(part));
  }
  for (std::uint32_t smp : r.members(v)) seen[smp] = 0;
  for (auto& p : out) {
    std::stable_sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  }
  return out;
}


std::size_t CountCrossSections(const std::vector<std::vector<std::uint32_t>>& parts) {
  std::size_t n = 0;
  for (const auto& p : parts) n += p.size() >= kCrossSectionSamples;
  return n;
}

// The Reeb nodes, other than v, that a part's samples have neighbour-graph
// edges to, among `allowed` (v's neighbours on the far side of the half).
std::set<std::uint32_t> Reached(const NeighborGraph& graph, const std::vector<std::uint32_t>& part,
                                const std::vector<std::uint32_t>& node_of,
                                const std::set<std::uint32_t>& allowed) {
  std::set<std::uint32_t> out;
  for (std::uint32_t x : part) {
    for (std::uint32_t e = graph.offset[x]; e < graph.offset[x + 1]; ++e) {
      const std::uint32_t u = node_of[graph.neighbor[e]];
      if (allowed.count(u)) out.insert(u);
    }
  }
  return out;
}

}  // namespace

absl::Status RevealHiddenLoops(const WorkingPoints& points, const NeighborGraph& graph,
                               const LoopOptions& options, ReebGraph* reeb, RunControl* control,
                               SurfaceSides* sides) {
  if (!options.reveal_hidden) return absl::OkStatus();
  ReebGraph& r = *reeb;
  if (r.distance.size() != points.size()) {
    return absl::InvalidArgumentError("RevealHiddenLoops needs the Reeb graph's geodesic distances");
  }
  // The run's normals when SimplifyLoops computed them; else this pass's own,
  // so that a piece judged here and left whole changes nothing downstream
  // (the embedding orients its normals on the cleaned-up graph).
  std::optional<SurfaceSides> own;
  SurfaceSides* judge = sides && sides->has_inward() ? sides : nullptr;
  double closed = -1;  // ClosedShare, on first need
  std::vector<std::uint32_t> node_of = NodeOfSample(r, points.size());
  std::vector<char> upper_half(points.size(), 0), seen(points.size(), 0);
  for (std::uint32_t v : r.Nodes()) {
    for (std::uint32_t smp : r.members(v)) {
      const double within = r.distance[smp] / r.slab + r.slab_phase - static_cast<double>(r.level(v));
      upper_half[smp] = within >= 0.5;
    }
  }
  for (std::uint32_t v : r.Nodes()) {
    if (control && control->cancelled()) return Cancelled();
    if (r.members(v).size() < 3 * kCrossSectionSamples) continue;
    HalfSlabParts halves = SplitByHalves(graph, r, v, upper_half, node_of, seen);
    for (const bool upper : {true, false}) {
      std::vector<std::vector<std::uint32_t>>& parts = halves[upper];
      if (CountCrossSections(parts) != 2 || CountCrossSections(halves[!upper]) != 1) continue;
      std::vector<std::uint32_t>& a = parts[0];
      std::vector<std::uint32_t>& b = parts[1];
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      // Both parts reach one and the same piece beyond their half.
      std::set<std::uint32_t> beyond;
      for (std::uint32_t u : r.neighbors(v)) {
        if (upper ? r.level(u) > r.level(v) : r.level(u) < r.level(v)) beyond.insert(u);
      }
      const std::set<std::uint32_t> from_a = Reached(graph, a, node_of, beyond);
      const std::set<std::uint32_t> from_b = Reached(graph, b, node_of, beyond);
      std::vector<std::uint32_t> common;
      std::set_intersection(from_a.begin(), from_a.end(), from_b.begin(), from_b.end(),
                            std::back_inserter(common));
      if (common.size() != 1) continue;
      // The hole between them: SimplifyLoops' tests for a tunnel.
      if (MinDistance(points, a, b) < options.min_width * LocalSpacing(graph, a, b)) continue;
      if (!judge) judge = &own.emplace(points, graph);
      const WindingNumber& winding = judge->Winding(r);
      if (closed < 0) closed = ClosedShare(points, r, winding);
      if (closed < kClosedScan) return absl::OkStatus();
      const Vec3 ca = Centroid(points, a), cb = Centroid(points, b);
      if (LeastWindingBetween(winding, ca, cb) > options.inside_winding * closed) continue;
      const std::vector<Vec3>& inward = judge->Inward(r);
      if (std::abs(Facing(inward, a, ca, b, cb)) > options.facing_arcs) continue;
      if (!IsCrossSection(inward, a) || !IsCrossSection(inward, b)) {
        continue;
      }
      // Split: the two parts become nodes, the rest of v another. The rest
      // keeps v's edges but the one to the piece beyond, which the parts take
      // instead, with one each to the rest: exactly one more cycle. Both
      // parts must touch the rest.
      const std::uint32_t far = common[0];
      std::vector<char> in_ab(points.size(), 0);  // splits are rare: a mask per split
      for (const std::vector<std::uint32_t>* part : {&a, &b}) {
        for (std::uint32_t smp : *part) in_ab[smp] = 1;
      }
      auto touches_rest = [&](const std::vector<std::uint32_t>& part) {
        for (std::uint32_t smp : part) {
          for (std::uint32_t e = graph.offset[smp]; e < graph.offset[smp + 1]; ++e) {
            const std::uint32_t y = graph.neighbor[e];
            if (node_of[y] == v && !in_ab[y]) return true;
          }
        }
        return false;
      };
      if (!touches_rest(a) || !touches_rest(b)) continue;
      std::vector<std::uint32_t> rest;
      for (std::uint32_t smp : r.members(v)) {
        if (!in_ab[smp]) rest.push_back(smp);
      }
      const std::vector<std::uint32_t> old_neighbors = r.neighbors(v);
      const std::vector<std::uint32_t> absorbed = r.absorbed(v);
      const std::int64_t level = r.level(v);
      r.Remove(v, kNone);
      const std::uint32_t na = r.AddNode(a, level), nb = r.AddNode(b, level);
      const std::uint32_t nr = r.AddNode(std::move(rest), level, absorbed);
      for (std::uint32_t id : {na, nb, nr}) {
        for (std::uint32_t smp : r.members(id)) node_of[smp] = id;
      }
      for (std::uint32_t u : old_neighbors) {
        if (u != far) r.AddEdge(nr, u);
      }
      for (std::uint32_t part : {na, nb}) {
        r.AddEdge(part, nr);
        r.AddEdge(part, far);
      }
      break;
    }
  }
  return absl::OkStatus();
}

absl::Status BridgeGaps(const WorkingPoints& points, const NeighborGraph& graph,
                        const BridgeOptions& options, ReebGraph* reeb, RunControl* control) {
  if (options.max_gap <= 0 && options.max_gap_radii <= 0) return absl::OkStatus();
  ReebGraph& r = *reeb;
  const std::vector<std::uint32_t> nodes = r.Nodes();
  UnionFind comp(r.capacity());
  for (std::uint32_t v : nodes) {
    for (std::uint32_t u : r.neighbors(v)) comp.Union(v, u);
  }
  // Samples of each component, and the closest pair between every two
  // components (each component's samples queried against a tree of the rest).
  std::map<std::uint32_t, std::vector<std::uint32_t>> samples;  // component root -> samples
  std::vector<std::uint32_t> node_of(points.size(), kNone);
  for (std::uint32_t v : nodes) {
    for (std::uint32_t s : r.members(v)) {
      samples[comp.Find(v)].push_back(s);
      node_of[s] = v;
    }
  }
  if (samples.size() < 2) return absl::OkStatus();
  struct Bridge {
    double gap;
    std::uint32_t a, b;  // samples
    bool operator<(const Bridge& o) const { return std::tie(gap, a, b) < std::tie(o.gap, o.a, o.b); }
  };
  std::vector<Bridge> bridges;
  for (const auto& [root, mine] : samples) {
    if (control && control->cancelled()) return Cancelled();
    std::vector<KdTree::Point> others;
    std::vector<std::uint32_t> other_id;
    for (const auto& [root2, theirs] : samples) {
      if (root2 == root) continue;
      for (std::uint32_t s : theirs) {
        others.push_back(points.position[s]);
        other_id.push_back(s);
      }
    }
    KdTree tree(others);
    Bridge best{std::numeric_limits<double>::infinity(), kNone, kNone};
    for (std::uint32_t s : mine) {
      const auto [d2, t] = tree.NearestOne(points.position[s], kNone);
      const Bridge cand{std::sqrt(d2), std::min(s, other_id[t]), std::max(s, other_id[t])};
      if (cand < best) best = cand;
    }
    if (best.a != kNone) bridges.push_back(best);
  }
  std::sort(bridges.begin(), bridges.end());
  UnionFind joined(r.capacity());
  for (const auto& [root, unused] : samples) joined.Union(root, root);
  for (const Bridge& b : bridges) {
    const std::uint32_t va = node_of[b.a], vb = node_of[b.b];
    // A hole that cuts a limb leaves a gap as wide as the hole, which scales
    // with the limb, not with the sampling: the gap may also be up to
    // max_gap_radii cross-section radii of the wider end.
    const double radius = std::max(Spread(points, r.members(va)), Spread(points, r.members(vb)));
    if (b.gap > std::max(options.max_gap * graph.median_spacing, options.max_gap_radii * radius)) continue;
    if (joined.Union(comp.Find(va), comp.Find(vb))) r.AddEdge(va, vb);
  }
  return absl::OkStatus();
}

// SpurOptions::defer_thin_limbs: a junction piece at least this many times
// the tip's spread (a fist next to its thumb: about 3; a fork of two prongs
// at a limb's end: about 1).
constexpr double kThinLimbJunctionSpread = 2.0;

absl::Status PruneSpurs(const WorkingPoints& points, const SpurOptions& options, ReebGraph* reeb,
                        RunControl* control) {
  ReebGraph& r = *reeb;
  // Deferred branches, removed like pruned ones until the pass ends: their
  // junction and, tip first, their nodes' samples and levels.
  struct Deferred {
    std::uint32_t junction;
    std::vector<std::vector<std::uint32_t>> members, absorbed;
    std::vector<std::int64_t> level;
  };
  std::vector<Deferred> deferred;
  for (;;) {
    if (control && control->cancelled()) return Cancelled();
    struct Spur {
      double length;
      std::uint32_t tip;
      std::vector<std::uint32_t> chain;  // tip .. junction
      bool deferred;
    };
    std::vector<Spur> spurs;
    for (std::uint32_t t : r.Nodes()) {
      if (r.neighbors(t).size() != 1) continue;
      std::vector<std::uint32_t> chain = r.Branch(t);
      const std::uint32_t j = chain.back();
      if (r.neighbors(j).size() < 3) continue;  // a path, not a branch
      const std::vector<std::uint32_t>& tip = r.members(t);
      const double length = double(std::llabs(r.level(t) - r.level(j))) * r.slab;
      const double reach = geometry::Distance(Centroid(points, tip), Centroid(points, r.members(j)));
      const double junction_radius = Spread(points, r.members(j));
      // Beyond the paper's pruning: a branch spanning few slabs is still a
      // limb when its tip is a cross-section that stands out of the
      // junction's radius by more than its own radius (a sparse scan's arm,
      // the dragon's foot, a tree's twig: few slabs where the slab is wide
      // for the limb). Its own radius, not its width: the tip's centroid
      // lies inside the limb's end, and the radius of a large junction
      // piece overstates how far the junction reaches towards the limb
      // (measured against its width, bench/RESULTS.md: realmesh recall up
      // in 29 of 231 cases and down in 1, passes unchanged; topology_eval's
      // three-level trees 11 -> 20 of 36 at 100k points). A noise bump's or a
      // hole's rim's tip is a few samples, or lies within.
      const auto short_limb = [&] {
        return tip.size() >= kCrossSectionSamples && reach > junction_radius + Spread(points, tip);
      };
      if ((length < options.min_slabs * r.slab && !short_limb()) || reach < options.min_reach * junction_radius) {
        // SpurOptions::defer_thin_limbs.
        // (Only when PruneSkeletonSpurs runs: min_reach > 0.)
        const bool thin_limb = options.defer_thin_limbs && options.min_reach > 0 &&
                               tip.size() >= kCrossSectionSamples && r.level(t) != 0 &&
                               junction_radius >= kThinLimbJunctionSpread * Spread(points, tip);
        spurs.push_back({length, t, std::move(chain), thin_limb});
      }
    }
    std::sort(spurs.begin(), spurs.end(),
              [](const Spur& x, const Spur& y) { return std::tie(x.length, x.tip) < std::tie(y.length, y.tip); });
    std::set<std::uint32_t> used;
    bool pruned = false;
    for (const Spur& s : spurs) {
      const std::uint32_t j = s.chain.back();
      if (used.count(j) || r.neighbors(j).size() < 3) continue;
      used.insert(j);
      if (s.deferred) {
        Deferred d{j, {}, {}, {}};
        for (std::size_t k = 0; k + 1 < s.chain.size(); ++k) {
          d.members.push_back(r.members(s.chain[k]));
          d.absorbed.push_back(r.absorbed(s.chain[k]));
          d.level.push_back(r.level(s.chain[k]));
        }
        deferred.push_back(std::move(d));
      }
      for (std::size_t k = 0; k + 1 < s.chain.size(); ++k) r.Remove(s.chain[k], j);
      pruned = true;
    }
    if (!pruned) break;
  }
  // Deferred branches come back, tip first, on the junction that absorbed
  // them (unless a later branch took the junction with it).
  for (Deferred& d : deferred) {
    if (!r.alive(d.junction)) continue;
    std::vector<std::uint32_t> samples;
    for (std::size_t k = 0; k < d.members.size(); ++k) {
      samples.insert(samples.end(), d.members[k].begin(), d.members[k].end());
      samples.insert(samples.end(), d.absorbed[k].begin(), d.absorbed[k].end());
    }
    r.Unabsorb(d.junction, samples);
    std::uint32_t prev = kNone;
    for (std::size_t k = 0; k < d.members.size(); ++k) {
      const std::uint32_t id = r.AddNode(std::move(d.members[k]), d.level[k], std::move(d.absorbed[k]));
      if (prev == kNone) {
        r.deferred_tips.push_back(id);
      } else {
        r.AddEdge(prev, id);
      }
      prev = id;
    }
    r.AddEdge(prev, d.junction);
  }
  return absl::OkStatus();
}

}  // namespace ogskel
