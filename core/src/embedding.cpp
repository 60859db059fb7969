#include "ogskel/core/embedding.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "absl/status/status.h"
#include "geometry.h"
#include "kd_tree.h"
#include "sample_geometry.h"
#include "surface_sides.h"
#include "winding.h"

namespace ogskel {
namespace {

using geometry::Vec3;
constexpr std::uint32_t kNone = Skeleton::kNoNode;

absl::Status Cancelled() {
  return absl::CancelledError("skeletonize cancelled while embedding the skeleton");
}

// An `accept` for MedialPlacer's searches that takes every point.
constexpr auto kAnyPoint = [](const Vec3&) { return true; };

// Point-weighted moments of a set of samples.
CellMoments MomentsOfSamples(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  CellMoments m;
  for (std::uint32_t s : samples) {
    CellMoments one;
    one.count = points.weight[s];
    one.mean = points.position[s];
    m = CellMoments::Merge(m, one);
  }
  return m;
}

// Moves nodes to the point of their samples' bounding box that is farthest
// from the surface while inside it (EmbeddingOptions::medial_nodes).
class MedialPlacer {
 public:
  // A new position must be this many times deeper (farther from the nearest
  // sample) than the centroid. 2 separates the two cases that matter: the
  // centroid of a one-sided (half-ring) cross-section lies near the scanned
  // surface, and the axis is about 2.8 times deeper; a full ring's centroid is
  // already about as deep as its axis.
  static constexpr double kDeeper = 2.0;
  // A circle through a cross-section's arc is trusted when its RMS residual
  // is below this share of its radius (a scanned tube: a few percent).
  static constexpr double kCircleResidual = 0.15;
  // Inside, for a node's new position: a winding number of at least this
  // share of MedianWinding() (the centres'). Just outside a noisy surface and
  // in the air between close parts the winding number drifts towards 0.5 of
  // the centres' (see kBendInside). At 0.5 a node (most often a boundary
  // node) could land there, as on a noisy dino's digit, outside the mesh,
  // and no bend moves it: bends test the inside of an edge, not its ends.
  // A one-sided view's axis stays within reach: the median winding number
  // at its placed nodes is 0.78-1.0 of its centres' (realmesh's one-sided
  // cases). realmesh at seeds 5000 / 7000 / 9000: 69 / 62 / 61 at 0.5;
  // 69 / 65 / 62 at 0.7, 0.75 and 0.9 (bench/RESULTS.md).
  static constexpr double kPlaceInside = 0.75;
  // Inside, for edges and the points they are bent through: at least this
  // share of the median winding number at the placed nodes, stricter than
  // kPlaceInside. Near a noisy or sparse surface, and in the air between
  // close parts (fingers, toes), the winding number drifts towards 0.5 while
  // a body's inside stays near 1; a segment that leaves a noisy scan's body
  // by less than the noise keeps 0.9 of it or more (realmesh: 167 of 231 at
  // 0.9, 171 at 0.925, 172 at 0.95 and at 0.98, bench/RESULTS.md).
  static constexpr double kBendInside = 0.95;
  // A segment is tested at this many - 1 interior points, a tenth of its
  // length apart.
  static constexpr int kSegmentChecks = 10;

  // `centres`: the nodes' centroids, inside the shape: the median winding
  // number there says how closed the scan is.
  // `sides`: the run's inward normals and winding number, computed from
  // `reeb` on the first search when no earlier stage did.
  MedialPlacer(const WorkingPoints& points, const NeighborGraph& graph, const ReebGraph& reeb,
               std::vector<Vec3> centres, SurfaceSides& sides)
      : points_(points), reeb_(reeb), centres_(std::move(centres)), sides_(sides),
        kept_(KeptSamples(graph)), tree_(Positions(points, kept_)) {}

  // A 5 x 5 x 5 grid over the box, then a 3 x 3 x 3 one around its best point
  // at a fifth of the step; the radius becomes the distance from there to the
  // nearest sample (the inscribed ball's, whatever part of the cross-section
  // was scanned). Sets with fewer than kCrossSectionSamples (16), or collinear or
  // coplanar ones (they bound no inside), keep their position and radius.
  void Place(const std::vector<std::uint32_t>& samples, Vec3* position, double* radius) const {
    const double start_d = Depth(*position);
    const auto [best, best_d] = Deepest(samples, *position, start_d, kPlaceInside * MedianWinding());
    // Only a clearly deeper point is taken: a tube's cross-section already has
    // its centroid on the axis, and small moves there would only make the
    // chain zigzag where pieces meet a junction.
    if (best_d > start_d && best_d >= kDeeper * start_d) {
      *position = best;
      *radius = best_d;
    }
  }

  // The median winding number at the given points (the placed nodes: on a
  // one-sided view's axis it is about 0.5, at its centroids more).
  double MedianWindingAt(const std::vector<Vec3>& at) const {
    const WindingNumber& winding = Winding();
    std::vector<double> w;
    for (const Vec3& q : at) w.push_back(winding.At(q));
    return w.empty() ? MedianWinding() : ClampedMedian(std::move(w));
  }

  // False when the kept samples are collinear or coplanar: they bound no
  // inside, and no edge can leave it.
  bool BoundsVolume() const {
    if (kept_.size() < 16) return false;
    const auto eig = geometry::SymmetricEigen(MomentsOfSamples(points_, kept_).cov);
    return eig.values[0] > 1e-6 * eig.values[2];
  }

  // Where the straight segment a-b leaves the shape between its ends: the
  // depth (distance to the nearest sample) of its test point with the lowest
  // winding number below `inside`, or -1 when there is none.
  double Leaves(const Vec3& a, const Vec3& b, double inside) const {
    const WindingNumber& winding = Winding();
    double lowest = inside, depth = -1;
    for (int t = 1; t < kSegmentChecks; ++t) {
      const Vec3 q = TestPoint(a, b, t);
      const double w = winding.At(q);
      if (w < lowest) {
        lowest = w;
        depth = Depth(q);
      }
    }
    return depth;
  }

  // Distance from q to the nearest kept sample.
  double Depth(const Vec3& q) const { return std::sqrt(tree_.NearestOne(q, kNone).first); }

  // Test point t (1 .. kSegmentChecks - 1) of the segment a-b.
  static Vec3 TestPoint(const Vec3& a, const Vec3& b, int t) {
    return geometry::Add(a, geometry::Scale(geometry::Sub(b, a), double(t) / kSegmentChecks));
  }

  // True when no test point of the segment a-b has a winding number below
  // `inside` (Leaves' test points, stopping at the first that fails).
  bool Stays(const Vec3& a, const Vec3& b, double inside) const {
    const WindingNumber& winding = Winding();
    // From the middle outwards: a segment that leaves does so mostly near its
    // middle, the ends being inside.
    for (int k = 1; k < kSegmentChecks; ++k) {
      const int t = kSegmentChecks / 2 + (k % 2 == 1 ? k / 2 : -(k / 2));
      if (winding.At(TestPoint(a, b, t)) < inside) return false;
    }
    return true;
  }

  // A point near the middle of a-b where the winding number is at least
  // `inside`: of the cube around the midpoint as wide as the segment is long
  // (a chord across a concave corner has the corner within it), the deepest
  // point through which both halves stay inside, or, when there is none, the
  // deepest inside point (its halves are then tested, and bent, again); its
  // depth, or 0 when no candidate qualifies. The deepest point alone is often
  // the middle of a thick body next to the chord (a camel's chest beside its
  // front leg): the half from there to the limb leaves again, and so do the
  // halves of every further bend, which all go back to the same deep point.
  std::pair<Vec3, double> InsideNearMiddle(const Vec3& a, const Vec3& b, double inside) const {
    const Vec3 mid = geometry::Scale(geometry::Add(a, b), 0.5);
    const double half = 0.5 * geometry::Distance(a, b);
    const Vec3 lo{mid[0] - half, mid[1] - half, mid[2] - half};
    const Vec3 hi{mid[0] + half, mid[1] + half, mid[2] + half};
    const auto bends_in = [&](const Vec3& q) { return Stays(a, q, inside) && Stays(q, b, inside); };
    Found plain;
    const auto through = DeepestInBox(lo, hi, mid, 0, inside, bends_in, &plain);
    if (through.second > 0) return through;
    // The search without the both-halves test: its first round's winner is
    // the first inside candidate of the round just made (the same grid, depths
    // and order); only its refinement is left.
    Vec3 best = plain.q;
    double best_d = plain.d;
    SearchRound(best, FineStep(lo, hi), 1, inside, kAnyPoint, &best, &best_d, nullptr);
    return {best, best_d};
  }

 private:
  // The deepest point inside the shape among the candidates of the samples'
  // box that are deeper than start_d (and the circle through them), or
  // {start, start_d} when there is none.
  std::pair<Vec3, double> Deepest(const std::vector<std::uint32_t>& samples, const Vec3& start,
                                  double start_d, double inside) const {
    if (samples.size() < sample_geometry::kCrossSectionSamples) return {start, start_d};
    const auto eig = geometry::SymmetricEigen(MomentsOfSamples(points_, samples).cov);
    if (!(eig.values[0] > 1e-6 * eig.values[2])) return {start, start_d};
    Vec3 lo = points_.position[samples[0]], hi = lo;
    for (std::uint32_t s : samples) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], points_.position[s][a]);
        hi[a] = std::max(hi[a], points_.position[s][a]);
      }
    }
    auto [best, best_d] = DeepestInBox(lo, hi, start, start_d, inside, kAnyPoint);
    const WindingNumber& winding = Winding();
    // A one-sided view of a thick part sees an arc of its cross-section, and
    // the axis may lie outside the arc's bounding box (an arc under half a
    // circle): the centre of the circle through the arc is then the better
    // candidate (the "circle fits for one-sided views" of
    // algorithm-notes.md Sec. 7). Only a circle that fits well and is no
    // larger than the samples' extent (an arc of at least about 60 degrees)
    // is trusted; a flat patch fits a huge circle far outside the shape.
    const sample_geometry::Circle circle = sample_geometry::FitCircle(points_, samples);
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    if (circle.fits && circle.residual < kCircleResidual && circle.radius <= extent) {
      const double d = Depth(circle.centre);
      if (d > best_d && winding.At(circle.centre) >= inside) {
        best_d = d;
        best = circle.centre;
      }
    }
    return {best, best_d};
  }

  struct Found {
    Vec3 q;
    double d;
  };
  static constexpr int kSteps = 5;  // the first round's grid: kSteps^3 over the box

  // The deepest point of a 5 x 5 x 5 grid over the box lo..hi, refined once
  // on a 3 x 3 x 3 grid a fifth of the step wide around it, that is deeper
  // than start_d, where the winding number is at least `inside` and that
  // `accept` takes; or {start, start_d}. `first_round_inside` (or null): the
  // first round's winner without `accept`, or {start, start_d}.
  template <typename Accept>
  std::pair<Vec3, double> DeepestInBox(const Vec3& lo, const Vec3& hi, const Vec3& start, double start_d,
                                       double inside, const Accept& accept,
                                       Found* first_round_inside = nullptr) const {
    const Vec3 step = CoarseStep(lo, hi);
    const Vec3 centre{lo[0] + 2.5 * step[0], lo[1] + 2.5 * step[1], lo[2] + 2.5 * step[2]};
    Vec3 best = start;
    double best_d = start_d;
    if (first_round_inside) *first_round_inside = {start, start_d};
    SearchRound(centre, step, 2, inside, accept, &best, &best_d, first_round_inside);
    SearchRound(best, FineStep(lo, hi), 1, inside, accept, &best, &best_d, nullptr);
    return {best, best_d};
  }

  // The first round's step, and the second's: a fifth of it.
  static Vec3 CoarseStep(const Vec3& lo, const Vec3& hi) {
    Vec3 step;
    for (int a = 0; a < 3; ++a) step[a] = (hi[a] - lo[a]) / kSteps;
    return step;
  }
  static Vec3 FineStep(const Vec3& lo, const Vec3& hi) { return geometry::Scale(CoarseStep(lo, hi), 1.0 / kSteps); }

  // One round of DeepestInBox: of the (2 half + 1)^3 grid points `step` apart
  // around `centre` that are deeper than *best_d, the deepest where the
  // winding number is at least `inside` and that `accept` takes becomes
  // *best. `first_inside` (or null): the deepest where the winding number is
  // at least `inside`, whatever `accept` says.
  template <typename Accept>
  void SearchRound(const Vec3& centre, const Vec3& step, int half, double inside, const Accept& accept,
                   Vec3* best, double* best_d, Found* first_inside) const {
    const WindingNumber& winding = Winding();
    struct Candidate {
      double d;
      Vec3 q;
    };
    std::vector<Candidate> candidates;
    for (int i = -half; i <= half; ++i) {
      for (int j = -half; j <= half; ++j) {
        for (int k = -half; k <= half; ++k) {
          const Vec3 q{centre[0] + i * step[0], centre[1] + j * step[1], centre[2] + k * step[2]};
          // Most of the box is shallower than the best so far: a sample
          // within best_d settles that without the nearest one's search.
          if (*best_d > 0 && tree_.AnyWithin(q, *best_d)) continue;
          const double d = Depth(q);
          if (d > *best_d) candidates.push_back({d, q});
        }
      }
    }
    // The deepest candidate inside the shape, so the deepest first: the
    // winding number (the costly test) is then evaluated until one passes,
    // not for every candidate deeper than the best so far (most of a thick
    // body's box is inside: one test instead of several).
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.d > b.d; });
    for (const Candidate& c : candidates) {
      if (winding.At(c.q) < inside) continue;
      if (first_inside) {
        *first_inside = {c.q, c.d};
        first_inside = nullptr;
      }
      if (accept(c.q)) {
        *best_d = c.d;
        *best = c.q;
        break;
      }
    }
  }

  // The winding number at the median centre: about 1 for a closed scan, 0.5
  // for a one-sided one (clamped to 0.25 .. 1); "inside" is relative to it.
  double MedianWinding() const {
    if (!median_) {
      const WindingNumber& winding = Winding();
      std::vector<double> w;
      for (const Vec3& c : centres_) w.push_back(winding.At(c));
      median_ = ClampedMedian(std::move(w));
    }
    return *median_;
  }
  // The winding number is taken or built on the first search (most runs on
  // tubular shapes need few).
  const WindingNumber& Winding() const { return sides_.Winding(reeb_); }

  static std::vector<std::uint32_t> KeptSamples(const NeighborGraph& graph) {
    std::vector<std::uint32_t> out;
    for (std::uint32_t s = 0; s < graph.size(); ++s) {
      if (!graph.stray[s]) out.push_back(s);
    }
    return out;
  }
  static std::vector<KdTree::Point> Positions(const WorkingPoints& points, const std::vector<std::uint32_t>& ids) {
    std::vector<KdTree::Point> out;
    for (std::uint32_t s : ids) out.push_back(points.position[s]);
    return out;
  }

  const WorkingPoints& points_;
  const ReebGraph& reeb_;
  std::vector<Vec3> centres_;
  SurfaceSides& sides_;
  std::vector<std::uint32_t> kept_;  // non-stray samples, the tree's points
  KdTree tree_;
  mutable std::optional<double> median_;  // winding number at the median centre
};

// Beyond the paper: an edge whose straight segment leaves the shape (between
// a junction and a limb across a concave part, or a one-sided view's arc)
// goes through an inside point near its middle instead, at most
// kMaxBends times over. Edges shorter than two sample spacings are left as
// they are: they cannot pass anything the sampling resolves.
void BendOutsideEdges(const MedialPlacer& medial, double spacing, Skeleton* sk) {
  constexpr int kMaxBends = 8;
  // The point a bend goes through must be at least this share as deep as the
  // segment where its winding number is lowest. A segment that leaves through
  // the surface is shallow there; one on the axis of a tube whose surface has
  // a hole is deep (about the radius) and only seems to leave, and the point
  // it would be bent through lies off the axis, shallower.
  constexpr double kShallowest = 0.5;
  struct Work {
    std::array<std::uint32_t, 2> edge;
    int bends;
  };
  if (!medial.BoundsVolume()) return;
  std::vector<Vec3> placed;
  for (const SkeletonNode& n : sk->nodes) placed.push_back(n.position);
  const double inside = MedialPlacer::kBendInside * medial.MedianWindingAt(placed);
  std::vector<Work> work;
  for (auto it = sk->edges.rbegin(); it != sk->edges.rend(); ++it) work.push_back({*it, 0});
  std::vector<std::array<std::uint32_t, 2>> out;
  while (!work.empty()) {
    const Work w = work.back();
    work.pop_back();
    const Vec3 a = sk->nodes[w.edge[0]].position, b = sk->nodes[w.edge[1]].position;
    const double low = w.bends < kMaxBends && geometry::Distance(a, b) > 2 * spacing ? medial.Leaves(a, b, inside) : -1;
    if (low >= 0) {
      const auto [q, depth] = medial.InsideNearMiddle(a, b, inside);
      if (depth > 0 && depth >= kShallowest * low) {
        SkeletonNode mid;
        mid.position = q;
        mid.radius = depth;
        const auto id = static_cast<std::uint32_t>(sk->nodes.size());
        sk->nodes.push_back(mid);
        // Depth first, the first half first: node ids follow the edges' order.
        work.push_back({{std::min(id, w.edge[1]), std::max(id, w.edge[1])}, w.bends + 1});
        work.push_back({{std::min(w.edge[0], id), std::max(w.edge[0], id)}, w.bends + 1});
        continue;
      }
    }
    out.push_back(w.edge);
  }
  std::sort(out.begin(), out.end());
  sk->edges = std::move(out);
}

// The radius of a piece's cross-section from its middle principal variance
// (a ring of radius r has r^2 / 2 in the two directions across its axis): a
// slab's ring, a long piece of tube and a cap's disc all give their radius
// (the disc r / sqrt 2), whatever the piece's length along the axis.
double CrossSectionRadius(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  const auto eig = geometry::SymmetricEigen(MomentsOfSamples(points, samples).cov);
  return std::sqrt(std::max(0.0, 2 * eig.values[1]));
}

// A branch from a tip, for the tip trims: its Reeb nodes from the tip to
// the one before its junction (junction kNone: a path, to its other end), and
// the first of them that no earlier trim has given away.
struct TipBranch {
  std::vector<std::uint32_t> chain;
  std::uint32_t junction = kNone;
  std::size_t first = 0;
};

TipBranch BranchFromTip(const ReebGraph& reeb, std::uint32_t tip, const std::vector<std::uint32_t>& heir) {
  TipBranch b;
  b.chain = reeb.Branch(tip);
  if (reeb.neighbors(b.chain.back()).size() > 2) {
    b.junction = b.chain.back();
    b.chain.pop_back();
  }
  while (b.first < b.chain.size() && heir[b.chain[b.first]] != kNone) ++b.first;
  return b;
}

// Beyond the paper: a branch does not fold back at its end. Where a limb
// ends broad or flat (a wrist cut square, a body's base), the geodesic source
// lies off the axis and the first slabs are oblique arcs; the medial search
// moves each of their nodes to the deepest point of its box, which lies up
// the limb, past the nodes of the first whole cross-sections. The branch then
// runs out and back again (on the fist, the wrist's nodes climb 0.11 up the
// forearm before the chain returns to the cross-sections; bench/RESULTS.md).
// Nodes near the tip that lie ahead of a node up to kFoldWindow further in,
// by more than kFoldSlack of their cross-section radius (ahead: nearer the
// branch's far end, its junction or the path's other end), are trimmed, with
// every node before them. Only nodes within kFoldReach cross-section radii of
// the tip are judged, and all the trimmed ones must lie within one
// cross-section radius of the new tip: a tip moves back by about a limb's
// radius at most, as the last inscribed ball lies about a radius inside a
// flat end. The rest is as for TrimCappedTips: the node next to the junction
// stays, the new tip stays outside the junction's ball, pieces of fewer than
// kCrossSectionSamples samples are not judged.
void TrimFoldedTips(const WorkingPoints& points, const ReebGraph& reeb, const std::vector<SkeletonNode>& place,
                    std::vector<std::uint32_t>* heir) {
  constexpr std::size_t kFoldWindow = 4;
  constexpr double kFoldSlack = 0.25;
  constexpr double kFoldReach = 2;
  std::vector<std::uint32_t>& h = *heir;
  // Per chain index: the node's cross-section radius, -1 for a scrap, NaN
  // until asked for.
  std::vector<double> radius_at;
  for (std::uint32_t tip : reeb.Nodes()) {
    if (reeb.neighbors(tip).size() != 1) continue;
    const TipBranch b = BranchFromTip(reeb, tip, h);
    const std::vector<std::uint32_t>& chain = b.chain;
    if (b.first + 2 >= chain.size()) continue;
    // Both loops below ask for the same nodes' radii: each is computed once.
    radius_at.assign(chain.size(), std::numeric_limits<double>::quiet_NaN());
    auto across = [&](std::size_t k) {
      if (std::isnan(radius_at[k])) {
        const std::vector<std::uint32_t>& m = reeb.members(chain[k]);
        radius_at[k] =
            m.size() < sample_geometry::kCrossSectionSamples ? -1.0 : CrossSectionRadius(points, m);
      }
      return radius_at[k];
    };
    const Vec3 far = place[b.junction != kNone ? b.junction : chain.back()].position;
    const Vec3 end = place[chain[b.first]].position;
    // new_tip: the first node to keep (every one before it folds back).
    std::size_t new_tip = b.first;
    for (std::size_t k = b.first; k + 1 < chain.size(); ++k) {
      const double radius = across(k);
      if (radius < 0) continue;
      if (geometry::Distance(end, place[chain[k]].position) > kFoldReach * radius) break;
      const double ahead = geometry::Distance(place[chain[k]].position, far) + kFoldSlack * radius;
      for (std::size_t j = k + 1; j < chain.size() && j <= k + kFoldWindow; ++j) {
        if (geometry::Distance(place[chain[j]].position, far) > ahead) new_tip = k + 1;
      }
    }
    new_tip = std::min(new_tip, chain.size() - 1);
    // Back off to a new tip with a cross-section that all the trimmed nodes
    // lie within, and outside the junction's ball.
    for (; new_tip > b.first; --new_tip) {
      const std::uint32_t t = chain[new_tip];
      const double radius = across(new_tip);
      if (radius < 0) continue;
      if (b.junction != kNone &&
          geometry::Distance(place[t].position, place[b.junction].position) <= place[b.junction].radius) {
        continue;
      }
      bool within = true;
      for (std::size_t k = b.first; k < new_tip; ++k) {
        within &= geometry::Distance(place[chain[k]].position, place[t].position) <= radius;
      }
      if (within) break;
    }
    // Each trimmed node's heir is the next one inwards; on a path, not past
    // what the trim from the other end took.
    for (std::size_t k = b.first; k < new_tip && h[chain[k + 1]] == kNone; ++k) h[chain[k]] = chain[k + 1];
  }
}

// Beyond the paper: a curve skeleton ends inside its limb, at the centre of
// the last inscribed ball (the medial axis does, and so does the
// mean-curvature-flow skeleton realmesh.py compares with), not on the
// surface. The Reeb graph's first pieces at a limb's end are caps or slivers
// of surface: at a rounded end small caps, at a flat end (a wrist cut square)
// the cap's disc and the rings just behind it, and where the slabs start on a
// broad end, arcs of small geodesic circles. Their nodes lie close to the
// surface: their inscribed ball (depth) is far smaller than their
// cross-section (CrossSectionRadius), where a node on a tube's axis has the
// two equal. Such nodes are trimmed from each tip inwards while they lie
// within one cross-section radius of the tip. A branch is shortened, never
// removed: the node next to its junction stays, and so does the last node of
// a path, and the new tip stays outside the junction's ball (a tip inside it
// is a bump, which PruneSkeletonSpurs would remove with the whole branch).
// Scraps of fewer than kCrossSectionSamples samples have no reliable
// cross-section and stay.
void TrimCappedTips(const WorkingPoints& points, const ReebGraph& reeb, const MedialPlacer& medial,
                    const std::vector<SkeletonNode>& place, std::vector<std::uint32_t>* heir) {
  // A node is capped when its depth is below this share of its piece's
  // cross-section radius: on a tube's axis the two are equal, at a flat cap's
  // centre the depth is 0 (realmesh at seeds 5000 / 7000: 66 / 60 at 0.35,
  // 68 / 61 at 0.5, 66 / 62 at 0.7; bench/RESULTS.md).
  constexpr double kCappedDepth = 0.5;
  std::vector<std::uint32_t>& h = *heir;
  for (std::uint32_t tip : reeb.Nodes()) {
    if (reeb.neighbors(tip).size() != 1) continue;
    const TipBranch b = BranchFromTip(reeb, tip, h);
    const std::vector<std::uint32_t>& chain = b.chain;
    const std::uint32_t junction = b.junction;
    if (b.first >= chain.size()) continue;
    const Vec3 end = place[chain[b.first]].position;
    // Each trimmed node's heir is the next one inwards. On a path, trimming
    // stops where the trimming from its other end did.
    for (std::size_t k = b.first; k + 1 < chain.size(); ++k) {
      const std::uint32_t x = chain[k], next = chain[k + 1];
      if (h[next] != kNone) break;
      if (reeb.members(x).size() < sample_geometry::kCrossSectionSamples) break;
      const Vec3 q = place[x].position;
      const double across = CrossSectionRadius(points, reeb.members(x));
      if (!(medial.Depth(q) < kCappedDepth * across)) break;
      if (geometry::Distance(end, q) > across) break;
      if (junction != kNone &&
          geometry::Distance(place[next].position, place[junction].position) <= place[junction].radius) {
        break;
      }
      h[x] = next;
    }
  }
}

}  // namespace

absl::StatusOr<Skeleton> EmbedReebGraph(PointCloudView cloud, const Octree& tree,
                                        const WorkingPoints& points, const NeighborGraph& graph,
                                        const ReebGraph& reeb, const EmbeddingOptions& options,
                                        bool compute_labels, RunControl* control,
                                        SurfaceSides* sides, std::vector<std::uint32_t>* node_of_reeb) {
  Skeleton sk;
  const std::vector<std::uint32_t> nodes = reeb.Nodes();
  // Each Reeb node's place: the centroid of its samples, with the spread
  // across them as radius, then (medial_nodes) the deepest inside point.
  std::vector<SkeletonNode> place(reeb.capacity());
  for (std::uint32_t v : nodes) {
    const CellMoments m = MomentsOfSamples(points, reeb.members(v));
    place[v].position = m.mean;
    place[v].radius = m.count > 0 ? m.SpreadAcross() : 0;
  }
  std::optional<SurfaceSides> own_sides;  // when the caller has none
  std::optional<MedialPlacer> medial;
  if (options.medial_nodes && !nodes.empty()) {
    std::vector<Vec3> centres;
    for (std::uint32_t v : nodes) centres.push_back(place[v].position);
    if (!sides) sides = &own_sides.emplace(points, graph);
    medial.emplace(points, graph, reeb, centres, *sides);
    for (std::uint32_t v : nodes) medial->Place(reeb.members(v), &place[v].position, &place[v].radius);
  }
  // Trimmed tip nodes hand their samples and weight to the next node inwards.
  std::vector<std::uint32_t> heir(reeb.capacity(), kNone);
  // Capped tips first, then folds (folds first, or the capped trim again
  // after them, lost more limbs' ends over realmesh's twelve samplings).
  if (medial && options.trim_capped_tips) TrimCappedTips(points, reeb, *medial, place, &heir);
  if (medial && options.trim_folded_tips) TrimFoldedTips(points, reeb, place, &heir);
  std::vector<std::uint32_t> index(reeb.capacity(), kNone);
  for (std::uint32_t v : nodes) {
    if (heir[v] != kNone) continue;
    index[v] = static_cast<std::uint32_t>(sk.nodes.size());
    sk.nodes.push_back(place[v]);
  }
  std::vector<std::uint32_t> node_of_sample(points.size(), kNone);  // placing samples only
  std::vector<std::uint32_t> label_of_sample(points.size(), kNone);
  if (node_of_reeb) node_of_reeb->assign(reeb.capacity(), kNone);
  for (std::uint32_t v : nodes) {
    std::uint32_t kept = v;
    while (heir[kept] != kNone) kept = heir[kept];
    if (node_of_reeb) (*node_of_reeb)[v] = index[kept];
    SkeletonNode& node = sk.nodes[index[kept]];
    for (std::uint32_t s : reeb.members(v)) {
      node.weight += points.weight[s];
      node_of_sample[s] = label_of_sample[s] = index[kept];
    }
    for (std::uint32_t s : reeb.absorbed(v)) {
      node.weight += points.weight[s];
      label_of_sample[s] = index[kept];
    }
  }
  if (control && control->cancelled()) return Cancelled();
  // Edges, each through the centroid of the samples where the two pieces meet.
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (std::uint32_t v : nodes) {
    for (std::uint32_t u : reeb.neighbors(v)) {
      if (v < u && index[v] != kNone && index[u] != kNone) edges.push_back({index[v], index[u]});
    }
  }
  std::sort(edges.begin(), edges.end());
  if (!options.boundary_nodes) {
    sk.edges = std::move(edges);
  } else {
    // Boundary samples of each edge: ends of neighbour-graph edges between the
    // two pieces, gathered in one pass.
    std::vector<std::vector<std::uint32_t>> boundary(edges.size());
    auto edge_id = [&](std::uint32_t a, std::uint32_t b) -> std::int64_t {
      const std::array<std::uint32_t, 2> key{std::min(a, b), std::max(a, b)};
      auto it = std::lower_bound(edges.begin(), edges.end(), key);
      return it != edges.end() && *it == key ? it - edges.begin() : -1;
    };
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      const std::uint32_t a = node_of_sample[s];
      if (a == kNone) continue;
      for (std::uint32_t e = graph.offset[s]; e < graph.offset[s + 1]; ++e) {
        const std::uint32_t b = node_of_sample[graph.neighbor[e]];
        if (b == kNone || b == a) continue;
        const std::int64_t id = edge_id(a, b);
        if (id >= 0) boundary[id].push_back(s);
      }
    }
    for (std::size_t k = 0; k < edges.size(); ++k) {
      std::vector<std::uint32_t>& b = boundary[k];
      std::sort(b.begin(), b.end());
      b.erase(std::unique(b.begin(), b.end()), b.end());
      if (b.empty()) {
        sk.edges.push_back(edges[k]);
        continue;
      }
      const CellMoments m = MomentsOfSamples(points, b);
      SkeletonNode mid;
      mid.position = m.mean;
      mid.radius = std::sqrt(std::max(0.0, m.cov[0] + m.cov[3] + m.cov[5]));
      if (medial) medial->Place(b, &mid.position, &mid.radius);
      const auto id = static_cast<std::uint32_t>(sk.nodes.size());
      sk.nodes.push_back(mid);
      sk.edges.push_back({edges[k][0], id});
      sk.edges.push_back({edges[k][1], id});
    }
    std::sort(sk.edges.begin(), sk.edges.end());
  }
  if (medial && options.bend_edges) BendOutsideEdges(*medial, graph.median_spacing, &sk);
  if (control && control->cancelled()) return Cancelled();
  if (compute_labels) {
    sk.point_labels.assign(cloud.size, kNone);
    for (std::uint32_t s = 0; s < points.size(); ++s) {
      if (label_of_sample[s] == kNone) continue;
      for (std::uint32_t k = points.first[s]; k < points.first[s + 1]; ++k) {
        sk.point_labels[tree.sorted_points[k]] = label_of_sample[s];
      }
    }
  }
  return sk;
}

absl::StatusOr<Skeleton> EmbedReducedGraph(PointCloudView cloud, const Octree& tree,
                                           const ReducedGraph& reduced, bool compute_labels,
                                           RunControl* control) {
  Skeleton sk;
  sk.nodes.resize(reduced.moments.size());
  for (std::size_t v = 0; v < reduced.moments.size(); ++v) {
    const CellMoments& m = reduced.moments[v];
    sk.nodes[v].position = m.mean;
    sk.nodes[v].weight = m.count;
    sk.nodes[v].radius = m.SpreadAcross();
  }
  sk.edges = reduced.edges;
  if (control && control->cancelled()) return Cancelled();
  if (compute_labels) {
    sk.point_labels.assign(cloud.size, kNone);
    for (std::size_t li = 0; li < tree.leaves.size(); ++li) {
      const OctreeLeaf& leaf = tree.leaves[li];
      for (std::uint32_t k = leaf.begin; k < leaf.end; ++k) {
        sk.point_labels[tree.sorted_points[k]] = reduced.vertex_of_input[li];
      }
    }
  }
  return sk;
}

}  // namespace ogskel
