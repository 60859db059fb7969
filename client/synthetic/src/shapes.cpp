// Synthetic scans: each shape but the plate is a union of capsules (tubes of
// constant radius around straight segments, closed by hemispheres) laid along
// known centre curves. The surface of a union of capsules is sampled area-uniformly by
// picking a capsule with probability proportional to its surface area, a
// uniform point on it, and dropping the point when it lies strictly inside any
// other capsule. Every random decision comes from its own xoshiro256** stream,
// so that e.g. switching on the rotation or the noise does not move the
// underlying surface samples.
#include "ogskel/synthetic/shapes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace ogskel::synthetic {
namespace {

using Vec3 = std::array<double, 3>;
constexpr double kPi = std::numbers::pi;

Vec3 Add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 Sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 Scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double Norm(const Vec3& a) { return std::sqrt(Dot(a, a)); }
Vec3 Normalized(const Vec3& a) {
  const double n = Norm(a);
  return n > 0 ? Scale(a, 1.0 / n) : Vec3{1, 0, 0};
}

// ---- PRNG: splitmix64 seeding, xoshiro256**, Box-Muller ----

std::uint64_t SplitMix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t x = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
    for (auto& w : s_) w = SplitMix64(x);
  }
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift, tiny bias is fine here).
  std::uint64_t Below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<unsigned __int128>(Next()) * n) >> 64);
  }
  double Gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    const double mag = std::sqrt(-2.0 * std::log(u1));
    spare_ = mag * std::sin(2 * kPi * u2);
    has_spare_ = true;
    return mag * std::cos(2 * kPi * u2);
  }
  Vec3 UnitVector() {
    const double z = Uniform(-1, 1);
    const double phi = 2 * kPi * Uniform();
    const double s = std::sqrt(std::max(0.0, 1 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0;
};

enum Stream : std::uint64_t {
  kSurfaceStream = 1,
  kLayoutStream,
  kHoleStream,
  kNoiseStream,
  kRotationStream,
  kOutlierStream,
};

// ---- geometry: capsules ----

struct Capsule {
  Vec3 a, b;
  double r = 1;
  Vec3 axis{1, 0, 0};  // unit a->b (arbitrary when a == b)
  double length = 0;
  Vec3 e1{0, 1, 0}, e2{0, 0, 1};  // orthonormal basis perpendicular to axis
  Vec3 mid;
  double bound_sq = 0;  // squared radius of a bounding sphere around mid
  double area = 0;
};

Capsule MakeCapsule(const Vec3& a, const Vec3& b, double r) {
  Capsule c;
  c.a = a;
  c.b = b;
  c.r = r;
  const Vec3 d = Sub(b, a);
  c.length = Norm(d);
  if (c.length > 0) c.axis = Scale(d, 1.0 / c.length);
  const Vec3 helper = std::abs(c.axis[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  c.e1 = Normalized(Cross(c.axis, helper));
  c.e2 = Cross(c.axis, c.e1);
  c.mid = Scale(Add(a, b), 0.5);
  const double bound = c.length / 2 + r;
  c.bound_sq = bound * bound;
  c.area = 2 * kPi * r * c.length + 4 * kPi * r * r;
  return c;
}

double SegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = Sub(b, a);
  const double len2 = Dot(d, d);
  double t = len2 > 0 ? Dot(Sub(p, a), d) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return Norm(Sub(p, Add(a, Scale(d, t))));
}

// A flat plate |x|, |y| <= half_width, |z| <= half_thickness with round
// through-holes (axis along z): the one shape that is not a union of capsules.
struct Plate {
  bool active = false;
  double half_width = 0, half_thickness = 0, hole_radius = 0;
  std::vector<std::array<double, 2>> holes;  // centres
};

struct Model {
  std::vector<Capsule> capsules;
  Plate plate;
  GroundTruth truth;  // object frame
  int main_axis = 0;  // density gradient axis
};

void AddTube(Model& m, const std::vector<Vec3>& polyline, double r) {
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i)
    m.capsules.push_back(MakeCapsule(polyline[i], polyline[i + 1], r));
}

std::vector<Vec3> Circle(const Vec3& centre, double radius, int segments) {
  std::vector<Vec3> pts;
  for (int i = 0; i <= segments; ++i) {
    const double t = 2 * kPi * (i % segments) / segments;
    pts.push_back({centre[0] + radius * std::cos(t), centre[1] + radius * std::sin(t), centre[2]});
  }
  return pts;
}

std::vector<Vec3> Arc(const Vec3& centre, double radius, double t0, double t1, int segments) {
  std::vector<Vec3> pts;
  for (int i = 0; i <= segments; ++i) {
    const double t = t0 + (t1 - t0) * i / segments;
    pts.push_back({centre[0] + radius * std::cos(t), centre[1] + radius * std::sin(t), centre[2]});
  }
  return pts;
}

constexpr int kCircleSegments = 128;

Model BuildTube(double r) {
  Model m;
  const std::vector<Vec3> axis = {{-8 * r, 0, 0}, {8 * r, 0, 0}};
  AddTube(m, axis, r);
  m.truth.curves.push_back(axis);
  m.truth.endpoints = 2;
  return m;
}

Model BuildRing(double r) {
  Model m;
  const std::vector<Vec3> circle = Circle({0, 0, 0}, 6 * r, kCircleSegments);
  AddTube(m, circle, r);
  m.truth.curves.push_back(circle);
  m.truth.cycles = 1;
  return m;
}

Model BuildY(double r) {
  Model m;
  m.main_axis = 1;
  for (int k = 0; k < 3; ++k) {
    const double t = kPi / 2 + k * 2 * kPi / 3;
    const std::vector<Vec3> arm = {{0, 0, 0}, {8 * r * std::cos(t), 8 * r * std::sin(t), 0}};
    AddTube(m, arm, r);
    m.truth.curves.push_back(arm);
  }
  m.truth.endpoints = 3;
  m.truth.junctions = 1;
  return m;
}

// Two tori (major radius 6r) whose centre circles overlap by r/2: the union of
// the solid tori is a genus-2 handlebody. Its skeleton is a theta graph: the
// two outer arcs plus a short bridge along x = 0 where the rings fuse.
Model BuildGenus2(double r) {
  Model m;
  const double big = 6 * r;
  const double half = big - 0.25 * r;  // centre circles at x = -half and x = +half
  AddTube(m, Circle({-half, 0, 0}, big, kCircleSegments), r);
  AddTube(m, Circle({half, 0, 0}, big, kCircleSegments), r);
  const double t0 = std::acos(half / big);
  const double h = big * std::sin(t0);
  const Vec3 top{0, h, 0}, bottom{0, -h, 0};
  std::vector<Vec3> left = Arc({-half, 0, 0}, big, t0, 2 * kPi - t0, 96);
  left.front() = top;
  left.back() = bottom;
  std::vector<Vec3> right = Arc({half, 0, 0}, big, kPi - t0, -(kPi - t0), 96);
  right.front() = top;
  right.back() = bottom;
  std::vector<Vec3> bridge;
  for (int i = 0; i <= 4; ++i) bridge.push_back({0, h - 2 * h * i / 4, 0});
  m.truth.curves = {left, right, bridge};
  m.truth.cycles = 2;
  m.truth.junctions = 2;
  return m;
}

// A tree in the XY plane (trunk along +y, small out-of-plane tilts): trunk
// with a side branch at 40% height and a fork at the top; every branch forks
// once more into twigs. 6 tips + the trunk base, 5 junctions. Radii shrink by
// about 0.72 per level. The layout jitters a little with the seed.
Model BuildTree(double r, std::uint64_t seed) {
  Model m;
  m.main_axis = 1;
  Rng rng(seed, kLayoutStream);
  auto direction = [](double angle_from_up, double tilt) {
    return Normalized({std::sin(angle_from_up), std::cos(angle_from_up), tilt});
  };
  auto deg = [](double d) { return d * kPi / 180; };
  int tips = 0, junctions = 0;
  // Grows a branch and its children; returns nothing, records capsules + truth.
  auto grow = [&](auto&& self, const Vec3& start, double angle, double length, double radius,
                  int levels) -> void {
    const double tilt = rng.Uniform(-0.2, 0.2);
    const Vec3 end = Add(start, Scale(direction(angle, tilt), length));
    AddTube(m, {start, end}, radius);
    m.truth.curves.push_back({start, end});
    if (levels == 0) {
      ++tips;
      return;
    }
    ++junctions;
    const double spread = deg(rng.Uniform(26, 34));
    const double skew = deg(rng.Uniform(-6, 6));
    for (int side : {-1, 1}) {
      self(self, end, angle + skew + side * spread, length * rng.Uniform(0.66, 0.76), radius * 0.72,
           levels - 1);
    }
  };
  const Vec3 base{0, 0, 0};
  const Vec3 fork_point{0, 4 * r, 0};
  const Vec3 top{0, 10 * r, 0};
  AddTube(m, {base, fork_point, top}, r);
  m.truth.curves.push_back({base, fork_point});
  m.truth.curves.push_back({fork_point, top});
  junctions += 2;  // the side-branch point and the top fork
  grow(grow, fork_point, deg(rng.Uniform(-62, -52)), 5.5 * r, 0.62 * r, 1);
  grow(grow, top, deg(rng.Uniform(-34, -26)), 6.5 * r, 0.74 * r, 1);
  grow(grow, top, deg(rng.Uniform(24, 32)), 6.5 * r, 0.74 * r, 1);
  // Junctions: the side-branch point and the top fork (counted above) plus the
  // end of every branch that forks again (counted in grow). Tips: twig ends.
  m.truth.endpoints = tips + 1;
  m.truth.junctions = junctions;
  return m;
}

// Straight bars along a lattice: x = x_i for every y in [lo, hi] and y = x_i
// for every x in [lo, hi]. Truth: the lattice's segments between crossings.
Model BuildLattice(const std::vector<double>& lines, double r) {
  Model m;
  const double lo = lines.front(), hi = lines.back();
  for (double c : lines) {
    AddTube(m, {{c, lo, 0}, {c, hi, 0}}, r);
    AddTube(m, {{lo, c, 0}, {hi, c, 0}}, r);
  }
  for (double c : lines) {
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
      m.truth.curves.push_back({{c, lines[i], 0}, {c, lines[i + 1], 0}});
      m.truth.curves.push_back({{lines[i], c, 0}, {lines[i + 1], c, 0}});
    }
  }
  const int k = static_cast<int>(lines.size()) - 1;  // windows per side
  m.truth.cycles = k * k;
  m.truth.junctions = (k - 1) * (k - 1) + 4 * (k - 1);  // inner crossings, T's on the border
  return m;
}

// A 2x2 window frame: bars of radius r at -6r, 0, 6r (windows 4r wide).
Model BuildWindows(double r) { return BuildLattice({-6 * r, 0, 6 * r}, r); }

// Two separate rings (major radius 4r) joined by a straight bar of length 4r
// between their centre circles (the rings' surfaces are 2r apart).
Model BuildEightBridge(double r) {
  Model m;
  const double big = 4 * r, c = big + 2 * r;
  const std::vector<Vec3> left = Circle({-c, 0, 0}, big, kCircleSegments);
  const std::vector<Vec3> right = Circle({c, 0, 0}, big, kCircleSegments);
  const std::vector<Vec3> bar = {{-2 * r, 0, 0}, {2 * r, 0, 0}};
  AddTube(m, left, r);
  AddTube(m, right, r);
  AddTube(m, bar, r);
  // The circles start at angle 0 (left: at the bar's end; right: opposite).
  std::vector<Vec3> right_from_bar = Arc({c, 0, 0}, big, kPi, 3 * kPi, kCircleSegments);
  m.truth.curves = {left, right_from_bar, bar};
  m.truth.cycles = 2;
  m.truth.junctions = 2;
  return m;
}

// Three tori (major radius 5r) fused in a row like genus2's two: genus 3. The
// truth is a chain of two theta graphs: the outer arcs of the end rings, the
// upper and lower arcs of the middle one and two short bridges at the fusions.
Model BuildPretzel(double r) {
  Model m;
  const double big = 5 * r;
  const double half = big - 0.25 * r;  // centres at -2 half, 0, 2 half; fusions at +-half
  for (int k = -1; k <= 1; ++k) AddTube(m, Circle({2 * half * k, 0, 0}, big, kCircleSegments), r);
  const double t0 = std::acos(half / big);
  const double h = big * std::sin(t0);
  const Vec3 lt{-half, h, 0}, lb{-half, -h, 0}, rt{half, h, 0}, rb{half, -h, 0};
  std::vector<Vec3> left = Arc({-2 * half, 0, 0}, big, t0, 2 * kPi - t0, 96);
  left.front() = lt;
  left.back() = lb;
  std::vector<Vec3> right = Arc({2 * half, 0, 0}, big, kPi - t0, -(kPi - t0), 96);
  right.front() = rt;
  right.back() = rb;
  std::vector<Vec3> top = Arc({0, 0, 0}, big, t0, kPi - t0, 48);
  top.front() = rt;
  top.back() = lt;
  std::vector<Vec3> bottom = Arc({0, 0, 0}, big, kPi + t0, 2 * kPi - t0, 48);
  bottom.front() = lb;
  bottom.back() = rb;
  std::vector<Vec3> bridge_l, bridge_r;
  for (int i = 0; i <= 4; ++i) {
    bridge_l.push_back({-half, h - 2 * h * i / 4, 0});
    bridge_r.push_back({half, h - 2 * h * i / 4, 0});
  }
  m.truth.curves = {left, right, top, bottom, bridge_l, bridge_r};
  m.truth.cycles = 3;
  m.truth.junctions = 4;
  return m;
}

// A binary tree of three levels above the trunk, in the XY plane with small
// out-of-plane tilts: trunk (r, 6r), two branches (0.72r, 6r), four
// sub-branches (0.52r, 4r), eight twigs (0.37r, 1.4r: shorter than two of their
// diameters). 8 tips + the trunk base, 7 junctions. The layout jitters a little
// with the seed.
Model BuildTree3(double r, std::uint64_t seed) {
  Model m;
  m.main_axis = 1;
  Rng rng(seed, kLayoutStream);
  auto deg = [](double d) { return d * kPi / 180; };
  const double lengths[] = {6 * r, 4 * r, 1.4 * r};
  const double radii[] = {0.72 * r, 0.52 * r, 0.37 * r};
  const double spreads[] = {35, 30, 32};
  int tips = 0, junctions = 0;
  auto grow = [&](auto&& self, const Vec3& start, double angle, int level) -> void {
    const double tilt = rng.Uniform(-0.15, 0.15);
    const Vec3 dir = Normalized({std::sin(angle), std::cos(angle), tilt});
    const Vec3 end = Add(start, Scale(dir, lengths[level]));
    AddTube(m, {start, end}, radii[level]);
    m.truth.curves.push_back({start, end});
    if (level == 2) {
      ++tips;
      return;
    }
    ++junctions;
    const double spread = deg(spreads[level + 1] + rng.Uniform(-3, 3));
    for (int side : {-1, 1}) self(self, end, angle + side * spread, level + 1);
  };
  const Vec3 base{0, 0, 0}, top{0, 6 * r, 0};
  AddTube(m, {base, top}, r);
  m.truth.curves.push_back({base, top});
  ++junctions;  // the trunk's fork
  for (int side : {-1, 1}) grow(grow, top, side * deg(spreads[0] + rng.Uniform(-3, 3)), 0);
  m.truth.endpoints = tips + 1;
  m.truth.junctions = junctions;
  return m;
}

// A plate 15r x 15r x r with 3x3 holes of radius 1.5r at a pitch of 5r (bars
// 2r wide between the holes, a border 1r wide). Truth: the lattice midway
// between the holes and along the border's middle (x, y = +-2.5r, +-7r): 9
// cycles, 12 junctions (4 crossings, 8 T's).
Model BuildPlate(double r) {
  Model m;
  m.plate.active = true;
  m.plate.half_width = 7.5 * r;
  m.plate.half_thickness = 0.5 * r;
  m.plate.hole_radius = 1.5 * r;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) m.plate.holes.push_back({5 * r * i, 5 * r * j});
  }
  const std::vector<double> lines = {-7 * r, -2.5 * r, 2.5 * r, 7 * r};
  for (double c : lines) {
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
      m.truth.curves.push_back({{c, lines[i], 0}, {c, lines[i + 1], 0}});
      m.truth.curves.push_back({{lines[i], c, 0}, {lines[i + 1], c, 0}});
    }
  }
  m.truth.cycles = 9;
  m.truth.junctions = 12;
  return m;
}

double PlateArea(const Plate& p) {
  const double w = 2 * p.half_width, t = 2 * p.half_thickness;
  const double faces = 2 * (w * w - double(p.holes.size()) * kPi * p.hole_radius * p.hole_radius);
  return faces + 4 * w * t + double(p.holes.size()) * 2 * kPi * p.hole_radius * t;
}

bool InHole(const Plate& p, double x, double y) {
  for (const auto& c : p.holes) {
    if ((x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]) < p.hole_radius * p.hole_radius) return true;
  }
  return false;
}

// An area-uniform point on the plate's surface and its outward normal.
void SamplePlate(const Plate& p, Rng& rng, Vec3& point, Vec3& normal) {
  const double w = 2 * p.half_width, t = 2 * p.half_thickness, hw = p.half_width;
  const double faces = 2 * (w * w - double(p.holes.size()) * kPi * p.hole_radius * p.hole_radius);
  const double sides = 4 * w * t;
  const double pick = rng.Uniform() * PlateArea(p);
  if (pick < faces) {
    double x, y;
    do {
      x = rng.Uniform(-hw, hw);
      y = rng.Uniform(-hw, hw);
    } while (InHole(p, x, y));
    const double z = pick < faces / 2 ? p.half_thickness : -p.half_thickness;
    point = {x, y, z};
    normal = {0, 0, z > 0 ? 1.0 : -1.0};
  } else if (pick < faces + sides) {
    const int side = static_cast<int>(rng.Below(4));
    const double u = rng.Uniform(-hw, hw), z = rng.Uniform(-p.half_thickness, p.half_thickness);
    const double sign = side % 2 == 0 ? 1.0 : -1.0;
    if (side < 2) {
      point = {sign * hw, u, z};
      normal = {sign, 0, 0};
    } else {
      point = {u, sign * hw, z};
      normal = {0, sign, 0};
    }
  } else {
    const auto& c = p.holes[rng.Below(p.holes.size())];
    const double phi = 2 * kPi * rng.Uniform(), z = rng.Uniform(-p.half_thickness, p.half_thickness);
    point = {c[0] + p.hole_radius * std::cos(phi), c[1] + p.hole_radius * std::sin(phi), z};
    normal = {-std::cos(phi), -std::sin(phi), 0};  // into the hole, away from the material
  }
}

Model BuildModel(Shape shape, double r, std::uint64_t seed) {
  switch (shape) {
    case Shape::kTube: return BuildTube(r);
    case Shape::kRing: return BuildRing(r);
    case Shape::kY: return BuildY(r);
    case Shape::kGenus2: return BuildGenus2(r);
    case Shape::kTree: return BuildTree(r, seed);
    case Shape::kWindows: return BuildWindows(r);
    case Shape::kEightBridge: return BuildEightBridge(r);
    case Shape::kPretzel: return BuildPretzel(r);
    case Shape::kTree3: return BuildTree3(r, seed);
    case Shape::kPlate: return BuildPlate(r);
  }
  return BuildTube(r);
}

// A uniform random rotation (Shoemake's method), row-major 3x3.
std::array<double, 9> RandomRotation(Rng& rng) {
  const double u1 = rng.Uniform(), u2 = rng.Uniform(), u3 = rng.Uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const double x = a * std::sin(2 * kPi * u2), y = a * std::cos(2 * kPi * u2);
  const double z = b * std::sin(2 * kPi * u3), w = b * std::cos(2 * kPi * u3);
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

Vec3 Apply(const std::array<double, 9>& m, const Vec3& p) {
  return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2], m[3] * p[0] + m[4] * p[1] + m[5] * p[2],
          m[6] * p[0] + m[7] * p[1] + m[8] * p[2]};
}
Vec3 ApplyTransposed(const std::array<double, 9>& m, const Vec3& p) {
  return {m[0] * p[0] + m[3] * p[1] + m[6] * p[2], m[1] * p[0] + m[4] * p[1] + m[7] * p[2],
          m[2] * p[0] + m[5] * p[1] + m[8] * p[2]};
}

bool InsideOther(const Model& m, std::size_t self, const Vec3& p) {
  for (std::size_t j = 0; j < m.capsules.size(); ++j) {
    if (j == self) continue;
    const Capsule& c = m.capsules[j];
    const Vec3 d = Sub(p, c.mid);
    if (Dot(d, d) >= c.bound_sq) continue;
    if (SegmentDistance(p, c.a, c.b) < c.r * (1 - 1e-9)) return true;
  }
  return false;
}

}  // namespace

absl::StatusOr<Shape> ParseShape(std::string_view name) {
  for (Shape s : kAllShapes)
    if (name == ShapeName(s)) return s;
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown shape '", std::string(name),
      "' (expected tube, ring, y, genus2, tree, windows, eight_bridge, pretzel, tree3 or plate)"));
}

std::string_view ShapeName(Shape shape) {
  switch (shape) {
    case Shape::kTube: return "tube";
    case Shape::kRing: return "ring";
    case Shape::kY: return "y";
    case Shape::kGenus2: return "genus2";
    case Shape::kTree: return "tree";
    case Shape::kWindows: return "windows";
    case Shape::kEightBridge: return "eight_bridge";
    case Shape::kPretzel: return "pretzel";
    case Shape::kTree3: return "tree3";
    case Shape::kPlate: return "plate";
  }
  return "unknown";
}

Scan GenerateScan(Shape shape, const ScanOptions& options) {
  const double r = options.radius > 0 ? options.radius : 1.0;
  Model model = BuildModel(shape, r, options.seed);

  // The rotation is drawn first so the one-sided test can use it: the object is
  // rotated, then scanned from view_direction in the output frame.
  std::array<double, 9> rot{1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (options.random_rotation) {
    Rng rot_rng(options.seed, kRotationStream);
    rot = RandomRotation(rot_rng);
  }
  bool one_sided = options.one_sided;
  Vec3 view_object{0, 0, 1};
  if (one_sided) {
    const Vec3 v = {options.view_direction[0], options.view_direction[1],
                    options.view_direction[2]};
    if (Norm(v) > 0 && std::isfinite(Norm(v)))
      view_object = ApplyTransposed(rot, Normalized(v));
    else
      one_sided = false;  // no direction: no side to keep
  }

  // Extent along the gradient axis (object frame).
  const int ax = model.main_axis;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Capsule& c : model.capsules) {
    lo = std::min({lo, c.a[ax] - c.r, c.b[ax] - c.r});
    hi = std::max({hi, c.a[ax] + c.r, c.b[ax] + c.r});
  }
  if (model.plate.active) {
    lo = -model.plate.half_width;
    hi = model.plate.half_width;
  }
  const double g = options.density_gradient > 0 && std::isfinite(options.density_gradient)
                       ? options.density_gradient
                       : 0.0;

  // Cumulative areas for picking a capsule.
  std::vector<double> cumulative;
  double total_area = 0;
  for (const Capsule& c : model.capsules) cumulative.push_back(total_area += c.area);

  Rng rng(options.seed, kSurfaceStream);
  std::vector<Vec3> surface;
  const std::uint64_t target = options.points;
  surface.reserve(target);
  const std::uint64_t max_candidates = 1000 + 200 * target;
  for (std::uint64_t n = 0; surface.size() < target && n < max_candidates; ++n) {
    Vec3 p, normal;
    if (model.plate.active) {
      SamplePlate(model.plate, rng, p, normal);
      const double u = rng.Uniform();
      if (one_sided && Dot(normal, view_object) <= 0) continue;
      if (g > 0 && hi > lo && u * (1 + g) > 1 + g * (p[ax] - lo) / (hi - lo)) continue;
      surface.push_back(p);
      continue;
    }
    const double pick = rng.Uniform() * total_area;
    const std::size_t ci = std::min<std::size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        model.capsules.size() - 1);
    const Capsule& c = model.capsules[ci];
    if (rng.Uniform() * c.area < 2 * kPi * c.r * c.length) {
      const double t = rng.Uniform() * c.length;
      const double phi = 2 * kPi * rng.Uniform();
      normal = Add(Scale(c.e1, std::cos(phi)), Scale(c.e2, std::sin(phi)));
      p = Add(Add(c.a, Scale(c.axis, t)), Scale(normal, c.r));
    } else {
      normal = rng.UnitVector();
      p = Add(Dot(normal, c.axis) < 0 ? c.a : c.b, Scale(normal, c.r));
    }
    // Draw the acceptance variate unconditionally to keep the stream aligned
    // whatever the options.
    const double u = rng.Uniform();
    if (one_sided && Dot(normal, view_object) <= 0) continue;
    if (g > 0 && hi > lo && u * (1 + g) > 1 + g * (p[ax] - lo) / (hi - lo)) continue;
    if (InsideOther(model, ci, p)) continue;
    surface.push_back(p);
  }

  // Holes around random surface points.
  if (options.holes > 0 && !surface.empty()) {
    Rng hole_rng(options.seed, kHoleStream);
    std::vector<Vec3> centres;
    for (int i = 0; i < options.holes; ++i) centres.push_back(surface[hole_rng.Below(surface.size())]);
    const double hr = std::max(0.0, options.hole_radius) * r;
    std::erase_if(surface, [&](const Vec3& p) {
      for (const Vec3& c : centres)
        if (Norm(Sub(p, c)) < hr) return true;
      return false;
    });
  }

  if (options.noise > 0) {
    Rng noise_rng(options.seed, kNoiseStream);
    const double sigma = options.noise * r;
    for (Vec3& p : surface)
      for (double& v : p) v += sigma * noise_rng.Gaussian();
  }

  Scan scan;
  scan.truth = std::move(model.truth);
  if (options.random_rotation) {
    for (Vec3& p : surface) p = Apply(rot, p);
    for (auto& curve : scan.truth.curves)
      for (Vec3& p : curve) p = Apply(rot, p);
  }

  // Outliers: uniform in the bounding box of the surface points.
  std::uint64_t outliers = 0;
  if (options.outliers > 0 && std::isfinite(options.outliers) && !surface.empty())
    outliers = static_cast<std::uint64_t>(std::llround(options.outliers * double(options.points)));
  scan.xyz.reserve(3 * (surface.size() + outliers));
  Vec3 bmin{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity()};
  Vec3 bmax = Scale(bmin, -1);
  for (const Vec3& p : surface) {
    for (int a = 0; a < 3; ++a) {
      bmin[a] = std::min(bmin[a], p[a]);
      bmax[a] = std::max(bmax[a], p[a]);
      scan.xyz.push_back(static_cast<float>(p[a]));
    }
  }
  if (outliers > 0) {
    Rng out_rng(options.seed, kOutlierStream);
    for (std::uint64_t i = 0; i < outliers; ++i)
      for (int a = 0; a < 3; ++a)
        scan.xyz.push_back(static_cast<float>(out_rng.Uniform(bmin[a], bmax[a])));
  }
  return scan;
}

}  // namespace ogskel::synthetic
