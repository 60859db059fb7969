#include "geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace ogskel::geometry {

Eigen3 SymmetricEigen(const std::array<double, 6>& u) {
  constexpr double tolerance = 1e-30;
  double a[3][3] = {{u[0], u[1], u[2]}, {u[1], u[3], u[4]}, {u[2], u[4], u[5]}};
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 32; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= tolerance * diag || off == 0) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- A J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {  // V <- V J
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return a[i][i] < a[j][j]; });
  Eigen3 out;
  for (int i = 0; i < 3; ++i) {
    const int k = order[i];
    out.values[i] = a[k][k];
    out.vectors[i] = {v[0][k], v[1][k], v[2][k]};
  }
  return out;
}

LeastEigen LeastEigenpair(const std::array<double, 6>& u) {
  LeastEigen out{{0, 0, 0}, {0, 0, 1}};
  double scale = 0;  // the matrix is scaled to entries of at most 1 (no overflow in the cubic)
  for (double x : u) scale = std::max(scale, std::abs(x));
  if (!(scale > 0) || !std::isfinite(scale)) return out;
  const double a00 = u[0] / scale, a01 = u[1] / scale, a02 = u[2] / scale;
  const double a11 = u[3] / scale, a12 = u[4] / scale, a22 = u[5] / scale;
  const double q = (a00 + a11 + a22) / 3;
  const double b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const double p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6;
  if (!(p2 > 1e-30)) {  // a multiple of the identity: every vector
    out.values = {q * scale, q * scale, q * scale};
    return out;
  }
  const double p = std::sqrt(p2);
  // det((A - qI) / p) / 2 = cos(3 phi).
  const double det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  const double phi = std::acos(std::clamp(det / (2 * p * p2), -1.0, 1.0)) / 3;
  const double largest = q + 2 * p * std::cos(phi);
  const double least = q + 2 * p * std::cos(phi + 2 * std::numbers::pi / 3);
  out.values = {least * scale, (3 * q - least - largest) * scale, largest * scale};
  const Vec3 rows[3] = {{a00 - least, a01, a02}, {a01, a11 - least, a12}, {a02, a12, a22 - least}};
  const Vec3 c[3] = {Cross(rows[0], rows[1]), Cross(rows[0], rows[2]), Cross(rows[1], rows[2])};
  int best = 0;
  for (int t = 1; t < 3; ++t) {
    if (Dot(c[t], c[t]) > Dot(c[best], c[best])) best = t;
  }
  int widest = 0;
  for (int t = 1; t < 3; ++t) {
    if (Dot(rows[t], rows[t]) > Dot(rows[widest], rows[widest])) widest = t;
  }
  const double row2 = Dot(rows[widest], rows[widest]);
  if (Dot(c[best], c[best]) > 1e-24 * row2 * row2) {
    out.vector = Scale(c[best], 1 / Norm(c[best]));
  } else {
    // Rank one: the two least coincide; any unit vector orthogonal to the row.
    Vec3 e1, e2;
    OrthonormalBasis(Scale(rows[widest], 1 / std::sqrt(row2)), &e1, &e2);
    out.vector = e1;
  }
  return out;
}

}  // namespace ogskel::geometry
