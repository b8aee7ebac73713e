// contact/obstacle.hh: the rigid motion of an obstacle with the load
// parameter (RigidMotion), checked against rotations worked out by hand and
// against the moved obstacle's distance and gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "contact/obstacle.hh"

namespace cmg::contact {
namespace {

void expect_point(const grid::Point& a, const grid::Point& b, double tol = 1e-14) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i;
}

TEST(RigidMotion, TranslationGrowsWithTheLoad) {
  RigidMotion m;
  m.translation = {0.0, 0.0, -0.4};
  EXPECT_TRUE(m.moves());
  expect_point(m.to_reference({1.0, 2.0, 3.0}, 0.5), {1.0, 2.0, 3.2});
  expect_point(m.rotate({0.3, 0.4, 0.5}, 1.0), {0.3, 0.4, 0.5});
  EXPECT_FALSE(RigidMotion{}.moves());
}

TEST(RigidMotion, RotationAboutAnAxisThroughItsCentre) {
  // 90° about z through (1, 0, 0) at t = 1: the moved obstacle's point
  // (1, 1, 0) is its reference point (2, 0, 0); at t = 0.5 the angle is 45°.
  RigidMotion m;
  m.axis = {0.0, 0.0, 2.0};  // normalised by the motion
  m.angle = std::numbers::pi / 2;
  m.centre = {1.0, 0.0, 0.0};
  expect_point(m.to_reference({1.0, 1.0, 0.0}, 1.0), {2.0, 0.0, 0.0});
  expect_point(m.rotate({1.0, 0.0, 0.0}, 1.0), {0.0, 1.0, 0.0});
  const double r = std::sqrt(0.5);
  expect_point(m.rotate({1.0, 0.0, 0.0}, 0.5), {r, r, 0.0});
  expect_point(m.to_reference({1.0 + r, r, 5.0}, 0.5), {2.0, 0.0, 5.0});
  // Rotation then translation: y = R(x − c) + c + tT.
  m.translation = {0.0, 0.0, 1.0};
  expect_point(m.to_reference({1.0, 1.0, 1.0}, 1.0), {2.0, 0.0, 0.0});
  // to_current is its inverse: where the reference point is at load t.
  expect_point(m.to_current({2.0, 0.0, 0.0}, 1.0), {1.0, 1.0, 1.0});
  for (const grid::Point y : {grid::Point{0.3, -0.2, 0.9}, grid::Point{-1.0, 2.0, 0.5}})
    expect_point(m.to_current(m.to_reference(y, 0.37), 0.37), y);
}

TEST(RigidMotion, APathIsInterpolatedBetweenItsKnots) {
  // Press down by 0.2 until t = 0.25, then slide by 2 in x: T(t) piecewise linear from T(0) = 0.
  RigidMotion m;
  m.translation = {9.0, 9.0, 9.0};  // replaced by the path
  m.path = {{0.25, 0.0, 0.0, -0.2}, {1.0, 2.0, 0.0, -0.2}};
  EXPECT_NO_THROW(m.check_path());
  EXPECT_TRUE(m.moves());
  expect_point(m.translation_at(0.0), {0.0, 0.0, 0.0});
  expect_point(m.translation_at(0.125), {0.0, 0.0, -0.1});
  expect_point(m.translation_at(0.25), {0.0, 0.0, -0.2});
  expect_point(m.translation_at(0.625), {1.0, 0.0, -0.2});
  expect_point(m.translation_at(1.0), {2.0, 0.0, -0.2});
  expect_point(m.to_reference({1.0, 0.5, 0.8}, 0.625), {0.0, 0.5, 1.0});
  RigidMotion bad = m;
  bad.path = {{0.5, 0, 0, 0}, {0.5, 1, 0, 0}};
  EXPECT_THROW(bad.check_path(), std::invalid_argument);  // loads must increase
  bad.path = {{0.5, 0, 0, 0}};
  EXPECT_THROW(bad.check_path(), std::invalid_argument);  // must end at 1
}

TEST(RigidMotion, MovedPlaneHasTheRotatedNormal) {
  // The half-space below z = 0 turned by 90° about x: its normal (0, 0, 1)
  // becomes (0, −1, 0), so the moved distance is −y.
  const auto plane = make_plane_obstacle({0, 0, 0}, {0, 0, 1});
  RigidMotion m;
  m.axis = {1.0, 0.0, 0.0};
  m.angle = std::numbers::pi / 2;
  for (const grid::Point y : {grid::Point{0.0, -2.0, 0.0}, grid::Point{0.3, 0.7, -1.1}}) {
    EXPECT_NEAR(plane->distance(m.to_reference(y, 1.0)), -y[1], 1e-14);
    expect_point(m.rotate(plane->gradient(m.to_reference(y, 1.0)), 1.0), {0.0, -1.0, 0.0});
  }
}

TEST(ObstacleHessian, CurvatureOfBallCylinderAndPlane) {
  // ∇²d against central differences of the analytic gradient; for the
  // ball the closed form (I − nnᵀ)/r: zero along the normal, 1/r across.
  const auto ball = make_sphere_obstacle({0.1, -0.2, 0.3}, 0.7);
  const auto cylinder = make_cylinder_obstacle({0.0, 0.0, 0.0}, {1.0, 1.0, 0.0}, 0.5);
  const auto plane = make_plane_obstacle({0, 0, 1}, {0.0, 0.6, 0.8});
  const grid::Point x{0.9, 0.4, -0.5};
  for (const Obstacle* o : {ball.get(), cylinder.get(), plane.get()}) {
    SCOPED_TRACE(o->describe());
    const std::array<double, 9> H = o->hessian(x);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      grid::Point a = x, b = x;
      a[k] += h;
      b[k] -= h;
      const grid::Point ga = o->gradient(a), gb = o->gradient(b);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(H[3 * i + k], (ga[i] - gb[i]) / (2 * h), 1e-7);
    }
  }
  const grid::Point v{0.8, 0.6, -0.8};  // x − centre
  const double r = std::sqrt(0.64 + 0.36 + 0.64);
  const std::array<double, 9> H = ball->hessian(x);
  double Hv[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Hv[i] += H[3 * i + j] * v[j];
  for (double c : Hv) EXPECT_NEAR(c, 0.0, 1e-14);   // no curvature along the normal
  EXPECT_NEAR(H[0] + H[4] + H[8], 2.0 / r, 1e-14);  // two principal curvatures 1/r
  for (double c : plane->hessian(x)) EXPECT_EQ(c, 0.0);
}

}  // namespace
}  // namespace cmg::contact
