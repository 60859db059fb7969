// The core's 3x3 symmetric eigensolvers (a private helper, core/src/geometry.h):
// the closed-form LeastEigenpair against Jacobi's SymmetricEigen and against
// matrices built from known eigenpairs, including repeated eigenvalues.
#include "geometry.h"

#include <array>
#include <utility>
#include <cmath>
#include <random>

#include "gtest/gtest.h"

namespace ogskel::geometry {
namespace {

// Q diag(l) Q^T for the orthonormal columns e0, e1, e2, as an upper triangle.
std::array<double, 6> FromEigenpairs(const Vec3& l, const Vec3& e0, const Vec3& e1, const Vec3& e2) {
  std::array<double, 6> out{0, 0, 0, 0, 0, 0};
  const Vec3 e[3] = {e0, e1, e2};
  const int row[6] = {0, 0, 0, 1, 1, 2}, col[6] = {0, 1, 2, 1, 2, 2};
  for (int k = 0; k < 6; ++k) {
    for (int t = 0; t < 3; ++t) out[k] += l[t] * e[t][row[k]] * e[t][col[k]];
  }
  return out;
}

Vec3 RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return Normalized(Vec3{n(rng), n(rng), n(rng)});
}

// |A v - l v| relative to the matrix's size.
double Residual(const std::array<double, 6>& u, const Vec3& v, double l) {
  const Vec3 av{u[0] * v[0] + u[1] * v[1] + u[2] * v[2], u[1] * v[0] + u[3] * v[1] + u[4] * v[2],
                u[2] * v[0] + u[4] * v[1] + u[5] * v[2]};
  double size = 0;
  for (double x : u) size = std::max(size, std::abs(x));
  return Norm(Sub(av, Scale(v, l))) / size;
}

TEST(LeastEigenpair, AgreesWithJacobiOnRandomCovariances) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> log_scale(-6, 6);
  for (int trial = 0; trial < 2000; ++trial) {
    // Covariances of a few random points, at scales from 1e-6 to 1e6.
    std::array<double, 6> u{0, 0, 0, 0, 0, 0};
    const double s = std::pow(10.0, log_scale(rng));
    std::normal_distribution<double> n(0, s);
    const int count = 3 + trial % 12;
    for (int i = 0; i < count; ++i) AddOuter({n(rng), n(rng), 0.1 * n(rng)}, &u);
    const Eigen3 jacobi = SymmetricEigen(u);
    const LeastEigen closed = LeastEigenpair(u);
    for (int t = 0; t < 3; ++t) EXPECT_NEAR(closed.values[t], jacobi.values[t], 1e-9 * jacobi.values[2]) << trial;
    EXPECT_NEAR(Norm(closed.vector), 1, 1e-12);
    EXPECT_LT(Residual(u, closed.vector, closed.values[0]), 1e-8) << trial;
    if (jacobi.values[0] < 0.5 * jacobi.values[1]) {  // a well separated least eigenvalue: the same axis
      EXPECT_GT(std::abs(Dot(closed.vector, jacobi.vectors[0])), 1 - 1e-9) << trial;
    }
  }
}

TEST(LeastEigenpair, FindsTheNormalOfAPlaneAndHandlesRepeatedValues) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 e0 = RandomUnit(rng);
    Vec3 e1, e2;
    OrthonormalBasis(e0, &e1, &e2);
    // Exactly flat (least 0), two equal in-plane values, and all three equal.
    // Where two values coincide the cubic's angle is near 0 or pi, and they
    // come to about the square root of rounding (see geometry.h).
    const LeastEigen flat = LeastEigenpair(FromEigenpairs({0, 2, 2}, e0, e1, e2));
    EXPECT_GT(std::abs(Dot(flat.vector, e0)), 1 - 1e-9) << trial;
    EXPECT_NEAR(flat.values[0], 0, 1e-12);
    EXPECT_NEAR(flat.values[1], 2, 1e-7);
    EXPECT_NEAR(flat.values[2], 2, 1e-7);
    // The two least equal: the vector is some unit vector of their plane.
    const LeastEigen line = LeastEigenpair(FromEigenpairs({1, 1, 5}, e1, e2, e0));
    EXPECT_NEAR(Norm(line.vector), 1, 1e-12);
    EXPECT_LT(std::abs(Dot(line.vector, e0)), 1e-7) << trial;
    EXPECT_NEAR(line.values[0], 1, 1e-7);
    EXPECT_NEAR(line.values[1], 1, 1e-7);
    EXPECT_NEAR(line.values[2], 5, 1e-7);
    const LeastEigen round = LeastEigenpair(FromEigenpairs({3, 3, 3}, e0, e1, e2));
    EXPECT_NEAR(Norm(round.vector), 1, 1e-12);
    for (int t = 0; t < 3; ++t) EXPECT_NEAR(round.values[t], 3, 1e-12);
  }
  // Axis-aligned planes: one row of A - least I is zero, so only some of the
  // cross products are not.
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    std::swap(e[0], e[axis]);
    const LeastEigen plane = LeastEigenpair(FromEigenpairs({0, 2, 5}, e[0], e[1], e[2]));
    EXPECT_NEAR(std::abs(Dot(plane.vector, e[0])), 1, 1e-12) << axis;
  }
  const LeastEigen zero = LeastEigenpair({0, 0, 0, 0, 0, 0});
  EXPECT_EQ(zero.values, (Vec3{0, 0, 0}));
  EXPECT_NEAR(Norm(zero.vector), 1, 0);
}

}  // namespace
}  // namespace ogskel::geometry
