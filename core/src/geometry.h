// Private: small dense linear algebra for 3-vectors and symmetric 3x3 matrices.
#pragma once

#include <array>
#include <cmath>

namespace ogskel::geometry {

using Vec3 = std::array<double, 3>;

inline Vec3 Sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 Add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 Scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double Norm(const Vec3& a) { return std::sqrt(Dot(a, a)); }
inline double Distance(const Vec3& a, const Vec3& b) { return Norm(Sub(a, b)); }
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3 Normalized(const Vec3& a) {
  const double n = Norm(a);
  return n > 0 ? Scale(a, 1 / n) : Vec3{1, 0, 0};
}

// Two unit vectors completing unit `t` to an orthonormal basis.
inline void OrthonormalBasis(const Vec3& t, Vec3* e1, Vec3* e2) {
  const Vec3 helper = std::abs(t[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  *e1 = Normalized(Cross(t, helper));
  *e2 = Cross(t, *e1);
}

// Adds d d^T to a symmetric 3x3 matrix given as its upper triangle (xx, xy,
// xz, yy, yz, zz): one term of a covariance.
inline void AddOuter(const Vec3& d, std::array<double, 6>* upper) {
  std::array<double, 6>& u = *upper;
  u[0] += d[0] * d[0];
  u[1] += d[0] * d[1];
  u[2] += d[0] * d[2];
  u[3] += d[1] * d[1];
  u[4] += d[1] * d[2];
  u[5] += d[2] * d[2];
}

// Eigen-decomposition of a symmetric 3x3 matrix given as its upper triangle
// (xx, xy, xz, yy, yz, zz) by cyclic Jacobi rotations. Eigenvalues ascending;
// vectors[i] is the unit eigenvector of values[i]. Rotations stop when the
// off-diagonal mass is at most 1e-30 times the diagonal's (to rounding).
struct Eigen3 {
  Vec3 values;
  std::array<Vec3, 3> vectors;
};
Eigen3 SymmetricEigen(const std::array<double, 6>& upper);

// The eigenvalues of a symmetric 3x3 matrix (upper triangle as above),
// ascending, in closed form (the trigonometric solution of the
// characteristic cubic, Smith 1961), and a unit eigenvector of the least:
// the largest cross product of two rows of A - values[0] I (Eberly 2014,
// "A robust eigensolver for 3 x 3 symmetric matrices"). A few times faster
// than SymmetricEigen, for the many tangent planes of a cloud. Values are
// exact to rounding, except that two coinciding ones come to about 1e-8 of
// the largest (the cubic's angle is then near 0 or pi). The vector is well
// defined only when the least eigenvalue is apart from the middle one; when
// they coincide it is some unit vector orthogonal to the largest's.
struct LeastEigen {
  Vec3 values;
  Vec3 vector;
};
LeastEigen LeastEigenpair(const std::array<double, 6>& upper);

}  // namespace ogskel::geometry
