#include "ogskel/formats/local_frame.h"

#include <cmath>
#include <limits>

#include "common.h"

namespace ogskel::io {
namespace {

using Box = std::array<double, 3>;

// A cloud is re-centred on an axis when it lies farther from 0 than this
// many times its extent: there float32 loses more than 2^-24 * 4 = 2.4e-7 of
// the extent, and the cloud is plainly not near the origin.
constexpr double kFarFactor = 4;

}  // namespace

void OriginFinder::Add(int axis, double value) {
  if (!(std::fabs(value) <= std::numeric_limits<float>::max())) return;
  lo_[axis] = std::min(lo_[axis], value);
  hi_[axis] = std::max(hi_[axis], value);
}

Origin OriginFinder::Choose() const {
  Origin origin = ChooseOrigin(lo_, hi_);
  // Where the double bounds take no origin the points become their narrowed
  // values, whose bounds are the narrowed bounds (narrowing is monotonic),
  // and reading back the float output decides on those: 0.9999999999 has
  // |centre| < 1 but is 1.0f (centre 1, extent 0). So decide on them here
  // too. Where an origin is taken the relative points lie within about half
  // a unit of 0, and a re-read leaves them there.
  std::array<double, 3> lo_float, hi_float;
  for (int a = 0; a < 3; ++a) {
    lo_float[a] = internal::NarrowToFloat(lo_[a]);
    hi_float[a] = internal::NarrowToFloat(hi_[a]);
  }
  const Origin as_float = ChooseOrigin(lo_float, hi_float);
  for (int a = 0; a < 3; ++a) {
    if (origin[a] == 0) origin[a] = as_float[a];
  }
  return origin;
}

Origin ChooseOrigin(const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
  Origin origin{0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    if (!(lo[a] <= hi[a])) continue;  // no finite value on this axis
    const double centre = lo[a] / 2 + hi[a] / 2;
    const double extent = hi[a] - lo[a];
    // Beyond 2^53 whole numbers are not exact (and beyond float's range the
    // values are not coordinates but garbage the core refuses as inf).
    // And at least one unit away: a cloud already re-centred (|centre| <=
    // 0.5) is never moved again, so reading back a cloud written relative to
    // its origin gives the same floats.
    if (std::fabs(centre) > kFarFactor * extent && std::fabs(centre) >= 1 &&
        std::fabs(centre) < 0x1p53) {
      origin[a] = std::nearbyint(centre);
    }
  }
  return origin;
}

float ToLocal(double value, double origin) { return internal::NarrowToFloat(value - origin); }

double FromLocal(double value, double origin) { return origin == 0 ? value : origin + value; }

void AddOrigin(const Origin& origin, Skeleton* skeleton) {
  if (origin == Origin{0, 0, 0}) return;
  for (SkeletonNode& node : skeleton->nodes) {
    for (int a = 0; a < 3; ++a) node.position[a] = FromLocal(node.position[a], origin[a]);
  }
}

Origin LocalizeDoubles(const double* xyz, std::size_t count, float* xyz_out) {
  OriginFinder finder;
  for (std::size_t i = 0; i < 3 * count; ++i) finder.Add(static_cast<int>(i % 3), xyz[i]);
  const Origin origin = finder.Choose();
  for (std::size_t i = 0; i < 3 * count; ++i) xyz_out[i] = ToLocal(xyz[i], origin[i % 3]);
  return origin;
}

Origin LocalizeFloats(float* xyz, std::size_t count) {
  Box lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  // Float min/max per axis (vectorises); non-finite values skipped.
  for (int a = 0; a < 3; ++a) {
    float l = std::numeric_limits<float>::infinity(), h = -l;
    for (std::size_t i = 0; i < count; ++i) {
      const float v = xyz[3 * i + a];
      if (v - v != 0) continue;  // NaN or inf
      l = std::min(l, v);
      h = std::max(h, v);
    }
    if (l <= h) {
      lo[a] = l;
      hi[a] = h;
    }
  }
  const Origin origin = ChooseOrigin(lo, hi);
  if (origin == Origin{0, 0, 0}) return origin;
  for (std::size_t i = 0; i < 3 * count; ++i) {
    const double o = origin[i % 3];
    if (o != 0) xyz[i] = ToLocal(xyz[i], o);
  }
  return origin;
}

}  // namespace ogskel::io
