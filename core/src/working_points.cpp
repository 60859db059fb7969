#include "ogskel/core/working_points.h"

#include <algorithm>
#include <bit>

#include "absl/status/status.h"

namespace ogskel {
namespace {

// How many points ahead the centroids ask for a point's coordinates (on the
// 1M dragon its share of the run fell from 6.2 to 4.7 %; 48 ahead did no
// better).
constexpr std::size_t kPrefetchAhead = 16;

// The coarse cells that share out the samples of a reduced cloud are those of
// the deepest level with no more than (samples / this) cells: each then gets
// 8 or more samples on average, so that its share follows its point count
// closely, while the cells stay small enough that a point which changes cell
// (a re-centred cloud rounds differently) changes the runs of few samples.
constexpr std::uint32_t kSamplesPerShareCell = 8;

// CellCounts: cells[d] is the number of non-empty octree cells at depth d.
// Two neighbours in Morton order lie in different cells at every depth at or
// below the one where their codes first differ, so one pass gives the count
// at every depth.
std::array<std::uint64_t, kMaxOctreeDepth + 1> CellCounts(const std::vector<std::uint64_t>& codes) {
  std::array<std::uint64_t, kMaxOctreeDepth + 2> first_split{};
  for (std::size_t i = 1; i < codes.size(); ++i) {
    const std::uint64_t x = codes[i] ^ codes[i - 1];
    if (x == 0) continue;
    const int bit = 63 - std::countl_zero(x);
    ++first_split[kMaxOctreeDepth - bit / 3];
  }
  std::array<std::uint64_t, kMaxOctreeDepth + 1> cells{};
  cells[0] = codes.empty() ? 0 : 1;
  for (int d = 1; d <= kMaxOctreeDepth; ++d) cells[d] = cells[d - 1] + first_split[d];
  return cells;
}

// The deepest depth with at most `most` cells (0 if none has).
int DeepestWithAtMost(const std::array<std::uint64_t, kMaxOctreeDepth + 1>& cells, std::uint64_t most) {
  int depth = 0;
  for (int d = 1; d <= kMaxOctreeDepth && cells[d] <= most; ++d) depth = d;
  return depth;
}

// The end of the run of sorted points from `begin` (before `end`) in one cell
// of the depth whose codes are the sorted codes shifted right by `shift`.
std::size_t CellEnd(const std::vector<std::uint64_t>& codes, std::size_t begin, std::size_t end, int shift) {
  std::size_t k = begin + 1;
  while (k < end && (codes[k] >> shift) == (codes[begin] >> shift)) ++k;
  return k;
}

// The centroid of sorted points [begin, end).
std::array<double, 3> Centroid(const Octree& tree, PointCloudView cloud, std::size_t begin, std::size_t end) {
  const std::size_t n = tree.sorted_points.size();
  double s[3] = {0, 0, 0};
  for (std::size_t k = begin; k < end; ++k) {
    // The points are read in Morton order, scattered over the cloud: the read
    // of one some way ahead is started now.
    if (k + kPrefetchAhead < n) __builtin_prefetch(cloud.point(tree.sorted_points[k + kPrefetchAhead]));
    const float* p = cloud.point(tree.sorted_points[k]);
    for (int a = 0; a < 3; ++a) s[a] += p[a];
  }
  const double w = double(end - begin);
  return {s[0] / w, s[1] / w, s[2] / w};
}

// AddSample adds the sample of sorted points [begin, end), at the centroid of
// those in [position_begin, position_end).
void AddSample(const Octree& tree, PointCloudView cloud, std::size_t begin, std::size_t end,
               std::size_t position_begin, std::size_t position_end, WorkingPoints* out) {
  out->position.push_back(Centroid(tree, cloud, position_begin, position_end));
  out->weight.push_back(double(end - begin));
  out->first.push_back(static_cast<std::uint32_t>(end));
}

absl::Status Cancelled() { return absl::CancelledError("skeletonize cancelled while sampling the cloud"); }

}  // namespace

absl::StatusOr<WorkingPoints> SampleCloud(const Octree& tree, PointCloudView cloud,
                                          const SamplingOptions& options, RunControl* control) {
  const std::vector<std::uint64_t>& codes = tree.sorted_codes;
  const std::size_t n = codes.size();
  const auto cells = CellCounts(codes);
  WorkingPoints out;
  out.first.push_back(0);

  // Up to the cap, every distinct point (finest cell) is a sample.
  if (cells[kMaxOctreeDepth] <= options.max_working_points) {
    out.depth = kMaxOctreeDepth;
    for (std::size_t i = 0; i < n;) {
      if (control && control->cancelled()) return Cancelled();
      const std::size_t j = CellEnd(codes, i, n, 0);
      AddSample(tree, cloud, i, j, i, j, &out);
      i = j;
    }
    return out;
  }

  // Above it: local runs. Octree cells one level finer than the deepest level
  // with at most `samples` cells are the atoms. Each cell of the share level
  // gets samples in proportion to its points, and its atoms, in Morton order,
  // are cut into that many runs of about equal point counts (an atom goes to
  // the run where its middle point falls). A sample stands for its run's
  // points and sits at the centroid of the run's heaviest atom (the first of
  // equal ones), where the run's points are densest: a stray point fills an
  // atom of its own and a noisy shell spreads over many light atoms, so the
  // sample stays on the surface. So stray points and noisy shells, which fill
  // an octree cell per point, get samples by their point count, not by the
  // cells they fill. The centroid of the run's middle atom or of the whole
  // run did worse on one-sided scans (bench/RESULTS.md, seventeenth
  // session). Every choice is made inside one share cell, from counts within
  // it and N, so a point that changes cell (a re-centred cloud rounds
  // differently) changes only its own cell's samples.
  const std::uint64_t samples = std::min(options.reduced_working_points, options.max_working_points);
  const int atom_depth = std::min(DeepestWithAtMost(cells, samples) + 1, kMaxOctreeDepth);
  const int share_depth = std::min(DeepestWithAtMost(cells, samples / kSamplesPerShareCell), atom_depth);
  const std::uint64_t to_share = samples - std::min(samples, cells[share_depth]);
  const int atom_shift = 3 * (kMaxOctreeDepth - atom_depth);
  const int share_shift = 3 * (kMaxOctreeDepth - share_depth);
  out.depth = atom_depth;
  for (std::size_t i = 0; i < n;) {
    if (control && control->cancelled()) return Cancelled();
    const std::size_t cell_end = CellEnd(codes, i, n, share_shift);
    const std::uint64_t points = cell_end - i;
    const std::uint64_t runs = 1 + points * to_share / n;
    // Run r holds the atoms whose middle point has rank in
    // [r * points / runs, (r + 1) * points / runs) among the cell's points.
    std::size_t run_begin = i;
    std::uint64_t run = 0;
    std::size_t heaviest_begin = i, heaviest_end = i;
    for (std::size_t a = i; a < cell_end;) {
      const std::size_t b = CellEnd(codes, a, cell_end, atom_shift);
      const std::uint64_t atom_run = ((a - i) + (b - a - 1) / 2) * runs / points;
      if (atom_run != run && a > run_begin) {
        AddSample(tree, cloud, run_begin, a, heaviest_begin, heaviest_end, &out);
        run_begin = a;
        heaviest_end = heaviest_begin = a;
      }
      run = atom_run;
      if (b - a > heaviest_end - heaviest_begin) {
        heaviest_begin = a;
        heaviest_end = b;
      }
      a = b;
    }
    AddSample(tree, cloud, run_begin, cell_end, heaviest_begin, heaviest_end, &out);
    i = cell_end;
  }
  return out;
}

}  // namespace ogskel
