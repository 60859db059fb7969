// ogskel/formats/local_frame.h: georeferenced coordinates as float32 points
// relative to an origin held in double precision.
//
// Float32 keeps about 7 significant digits: at a UTM-like 5,400,000 m its
// step is 0.5 m, so a scan stored as absolute float32 is snapped to 0.5 m
// bands. The readers therefore subtract an origin in double precision before
// anything becomes float, the core runs on the relative points, and every
// output adds the origin back (in double precision).
#pragma once

#include <array>
#include <cstddef>

#include "ogskel/core/skeleton.h"

namespace ogskel::io {

using Origin = std::array<double, 3>;

// ChooseOrigin picks the origin of a cloud from its bounding box, axis by
// axis: the integer nearest to the box's centre on an axis where the box lies
// farther from 0 than 4 times its own size (|centre| > 4 * extent; there
// float32 would lose more than 2.4e-7 of the extent) and 1 <= |centre| < 2^53,
// else 0. So a cloud near 0 is left exactly as it is, and a cloud shifted by
// whole units (a projected CRS in metres) gets an origin shifted by the same
// amount and the same relative points: the same skeleton, shifted.
Origin ChooseOrigin(const std::array<double, 3>& lo, const std::array<double, 3>& hi);

// OriginFinder collects a cloud's bounds value by value, as float32 sees
// them: NaN, inf and values beyond float32's range (which become inf) are
// left out, on every reading path alike, so a cloud read back from its own
// float output gets the same origin. Choose() is ChooseOrigin of the bounds,
// and, on an axis where that is 0, ChooseOrigin of the bounds narrowed to
// float32 (which a float re-read sees: 0.9999999999 is 1.0f).
class OriginFinder {
 public:
  void Add(int axis, double value);
  Origin Choose() const;

 private:
  std::array<double, 3> lo_{kEmpty, kEmpty, kEmpty};
  std::array<double, 3> hi_{-kEmpty, -kEmpty, -kEmpty};
  static constexpr double kEmpty = __builtin_inf();
};

// ToLocal is one coordinate made relative to its axis' origin, as float32
// (out-of-range values become +-inf, NaN stays NaN).
float ToLocal(double value, double origin);

// FromLocal is the inverse in double precision: origin + value, and value
// itself where the origin is 0 (so -0.0 stays -0.0).
double FromLocal(double value, double origin);

// AddOrigin moves every node of a skeleton computed on relative points back
// to the input's coordinates (radii and weights do not change).
void AddOrigin(const Origin& origin, Skeleton* skeleton);

// LocalizeDoubles turns `count` interleaved double x, y, z into float32
// points relative to ChooseOrigin of their bounds (non-finite values are
// ignored for the bounds, and so are values beyond float32's range, which
// become inf; both are kept, as NaN or inf, for the core to refuse).
// `xyz_out` receives 3 * count floats.
Origin LocalizeDoubles(const double* xyz, std::size_t count, float* xyz_out);

// LocalizeFloats re-centres float32 points in place when ChooseOrigin of
// their bounds is not 0 (a float cloud already far from 0: its values are
// kept as exactly as float allows, the core gets small numbers); returns the
// origin, (0, 0, 0) when nothing changed.
Origin LocalizeFloats(float* xyz, std::size_t count);

}  // namespace ogskel::io
