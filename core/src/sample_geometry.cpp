#include "sample_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ogskel::sample_geometry {

Vec3 Centroid(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  Vec3 c{0, 0, 0};
  for (std::uint32_t s : samples) c = geometry::Add(c, points.position[s]);
  return samples.empty() ? c : geometry::Scale(c, 1.0 / double(samples.size()));
}

double CentroidGapRatio(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  if (samples.size() < 8) return 1;
  const Vec3 c = Centroid(points, samples);
  double nearest = std::numeric_limits<double>::infinity(), sum2 = 0;
  for (std::uint32_t s : samples) {
    const double d = geometry::Distance(points.position[s], c);
    nearest = std::min(nearest, d);
    sum2 += d * d;
  }
  const double rms = std::sqrt(sum2 / double(samples.size()));
  return rms > 0 ? nearest / rms : 1;
}

namespace {
std::array<double, 6> Covariance(const WorkingPoints& points, const std::vector<std::uint32_t>& samples,
                                 const Vec3& c) {
  std::array<double, 6> cov{0, 0, 0, 0, 0, 0};
  for (std::uint32_t s : samples) {
    geometry::AddOuter(geometry::Sub(points.position[s], c), &cov);
  }
  for (double& x : cov) x /= double(samples.size());
  return cov;
}
}  // namespace

double Spread(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  if (samples.size() < 3) return 0;
  const auto eig = geometry::SymmetricEigen(Covariance(points, samples, Centroid(points, samples)));
  return std::sqrt(std::max(0.0, eig.values[1] + eig.values[2]));
}

double MinDistance(const WorkingPoints& points, const std::vector<std::uint32_t>& a,
                   const std::vector<std::uint32_t>& b) {
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t x : a) {
    for (std::uint32_t y : b) {
      const Vec3 d = geometry::Sub(points.position[x], points.position[y]);
      best = std::min(best, geometry::Dot(d, d));
    }
  }
  return std::sqrt(best);
}

Circle FitCircle(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  Circle out;
  if (samples.size() < 3) return out;
  const Vec3 c = Centroid(points, samples);
  const auto eig = geometry::SymmetricEigen(Covariance(points, samples, c));
  const Vec3 &e1 = eig.vectors[2], &e2 = eig.vectors[1];
  // Normal equations of min sum (x^2 + y^2 + D x + E y + F)^2.
  double a[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, b[3] = {0, 0, 0};
  std::vector<std::array<double, 2>> xy(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Vec3 d = geometry::Sub(points.position[samples[k]], c);
    const double x = geometry::Dot(d, e1), y = geometry::Dot(d, e2), z = x * x + y * y;
    xy[k] = {x, y};
    const double row[3] = {x, y, 1};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) a[i][j] += row[i] * row[j];
      b[i] -= row[i] * z;
    }
  }
  auto det3 = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  const double det = det3(a);
  if (!(std::abs(det) > 1e-300)) return out;
  double sol[3];
  for (int col = 0; col < 3; ++col) {
    double m[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m[i][j] = j == col ? b[i] : a[i][j];
    }
    sol[col] = det3(m) / det;
  }
  const double cx = -sol[0] / 2, cy = -sol[1] / 2, r2 = cx * cx + cy * cy - sol[2];
  if (!(r2 > 0)) return out;
  const double r = std::sqrt(r2);
  double sum2 = 0;
  for (const auto& [x, y] : xy) {
    const double e = std::hypot(x - cx, y - cy) - r;
    sum2 += e * e;
  }
  out.fits = true;
  out.centre = geometry::Add(c, geometry::Add(geometry::Scale(e1, cx), geometry::Scale(e2, cy)));
  out.radius = r;
  out.residual = std::sqrt(sum2 / double(xy.size())) / r;
  return out;
}

double CircleResidual(const WorkingPoints& points, const std::vector<std::uint32_t>& samples) {
  const Circle circle = FitCircle(points, samples);
  return circle.fits ? circle.residual : 9;
}

double SegmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection 5.1.9).
  const Vec3 d1 = geometry::Sub(p1, p0), d2 = geometry::Sub(q1, q0), r = geometry::Sub(p0, q0);
  const double a = geometry::Dot(d1, d1), e = geometry::Dot(d2, d2), f = geometry::Dot(d2, r);
  double s = 0, t = 0;
  if (a <= 1e-300 && e <= 1e-300) return geometry::Norm(r);
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = geometry::Dot(d1, r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = geometry::Dot(d1, d2), denom = a * e - b * b;
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return geometry::Distance(geometry::Add(p0, geometry::Scale(d1, s)), geometry::Add(q0, geometry::Scale(d2, t)));
}

double LineDistance(const Vec3& q, const Vec3& p0, const Vec3& p1) {
  const Vec3 u = geometry::Normalized(geometry::Sub(p1, p0));
  const Vec3 d = geometry::Sub(q, p0);
  return geometry::Norm(geometry::Sub(d, geometry::Scale(u, geometry::Dot(d, u))));
}

}  // namespace ogskel::sample_geometry
