// The prescribed motion's mathematics (geometry/body_path.hpp, geometry/orientation.hpp)
// against values worked out by hand: the exact integral of a piecewise-linear velocity, its
// extremes, Rodrigues' rotation and the quaternion of a known rotation.
#include <gtest/gtest.h>

#include <cmath>

#include "expect_vec.hpp"
#include "geometry/body_path.hpp"
#include "geometry/orientation.hpp"

namespace intrude {
namespace {

using test::expect_vec;

// v_x: 1 m/s for 1 s, then linear from 1 to -1 m/s over 2 s, then -1 m/s held past the end.
BodyPath zigzag() {
  return BodyPath({{0.0, {1.0, 0.0, 0.0}, {}}, {1.0, {1.0, 0.0, 0.0}, {}}, {3.0, {-1.0, 0.0, 2.0}, {0.0, 0.0, 4.0}}});
}

TEST(BodyPath, DisplacementIsTheExactIntegral) {
  const BodyPath p = zigzag();
  EXPECT_DOUBLE_EQ(p.duration_s(), 3.0);
  // By hand: x(t) = t for t <= 1; x(1 + s) = 1 + s - s^2 / 2 for s in [0, 2] (v = 1 - s);
  // z(1 + s) = s^2 / 2 (v_z = s); past 3 s the last velocity holds.
  EXPECT_DOUBLE_EQ(p.displacement(0.5).x, 0.5);
  EXPECT_DOUBLE_EQ(p.displacement(1.0).x, 1.0);
  EXPECT_DOUBLE_EQ(p.displacement(2.0).x, 1.5);
  EXPECT_DOUBLE_EQ(p.displacement(2.0).z, 0.5);
  EXPECT_DOUBLE_EQ(p.displacement(3.0).x, 1.0);
  EXPECT_DOUBLE_EQ(p.displacement(3.0).z, 2.0);
  EXPECT_DOUBLE_EQ(p.displacement(4.0).x, 0.0);
  EXPECT_DOUBLE_EQ(p.displacement(4.0).z, 4.0);
}

TEST(BodyPath, VelocityIsLinearBetweenKnots) {
  const BodyPath p = zigzag();
  expect_vec(p.velocity(0.25), {1.0, 0.0, 0.0}, 0.0);
  expect_vec(p.velocity(2.0), {0.0, 0.0, 1.0}, 1e-15);
  expect_vec(p.velocity(5.0), {-1.0, 0.0, 2.0}, 0.0);
  expect_vec(p.angular_velocity(2.5), {0.0, 0.0, 3.0}, 1e-15);
  EXPECT_DOUBLE_EQ(p.peak_speed_m_s(), std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(p.peak_angular_speed_rad_s(), 4.0);
}

TEST(BodyPath, ExtentFindsTheTurningPoint) {
  // x turns back where v_x = 0, at t = 2 (x = 1.5); the least x is the start's 0.
  const PathExtent e = zigzag().extent();
  EXPECT_DOUBLE_EQ(e.high.x, 1.5);
  EXPECT_DOUBLE_EQ(e.low.x, 0.0);
  EXPECT_DOUBLE_EQ(e.high.z, 2.0);
  EXPECT_DOUBLE_EQ(e.low.z, 0.0);
}

TEST(Rotation, RodriguesQuarterTurns) {
  expect_vec(rotated({1.0, 0.0, 0.0}, {0.0, 0.0, 0.5 * M_PI}), {0.0, 1.0, 0.0}, 1e-15);
  expect_vec(rotated({0.0, 0.0, 1.0}, {0.0, 0.5 * M_PI, 0.0}), {1.0, 0.0, 0.0}, 1e-15);
  // About the diagonal by 120 degrees: x -> y -> z -> x.
  const double a = 2.0 * M_PI / 3.0 / std::sqrt(3.0);
  expect_vec(rotated({1.0, 0.0, 0.0}, {a, a, a}), {0.0, 1.0, 0.0}, 1e-15);
}

TEST(Orientation, QuaternionOfKnownRotations) {
  const Quaternion identity = orientation_quaternion({1.0, 0.0, 0.0}, {0.0, 0.0, 1.0});
  EXPECT_DOUBLE_EQ(identity.w, 1.0);
  EXPECT_DOUBLE_EQ(identity.y, 0.0);
  // About y by theta: own x = (cos, 0, -sin), own z = (sin, 0, cos); q = (cos theta/2, 0, sin theta/2, 0).
  for (double theta : {0.3, 2.0, 3.1}) {
    const Quaternion q = orientation_quaternion({std::cos(theta), 0.0, -std::sin(theta)}, {std::sin(theta), 0.0, std::cos(theta)});
    EXPECT_NEAR(q.w, std::cos(0.5 * theta), 1e-15) << theta;
    EXPECT_NEAR(q.x, 0.0, 1e-15);
    EXPECT_NEAR(q.y, std::sin(0.5 * theta), 1e-15) << theta;
    EXPECT_NEAR(q.z, 0.0, 1e-15);
  }
  // Half a turn about x: own x = x, own z = -z; q = (0, 1, 0, 0).
  const Quaternion half = orientation_quaternion({1.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
  EXPECT_NEAR(half.w, 0.0, 1e-15);
  EXPECT_NEAR(half.x, 1.0, 1e-15);
}

}  // namespace
}  // namespace intrude
