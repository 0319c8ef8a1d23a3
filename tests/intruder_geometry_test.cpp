// Closest point, outward normal and distance of the intruder shapes, by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/body.hpp"

#include "expect_vec.hpp"

namespace intrude {
namespace {

using test::expect_vec;

// Rod: bottom disk centred at (0, 0, 1), radius 0.01, axis up.
const Body rod = Body::rod({0, 0, 1}, {0, 0, 1}, 0.01);

TEST(RodGeometry, BelowTheBottomDisk) {
  const SurfacePoint s = rod.closest({0.004, -0.003, 0.999});
  EXPECT_NEAR(s.distance, 0.001, 1e-14);
  expect_vec(s.normal, {0, 0, -1});
  expect_vec(s.point, {0.004, -0.003, 1.0});
}

TEST(RodGeometry, OffTheRimEdge) {
  // 3 mm out and 4 mm below the rim: 5 mm from the rim point (0.01, 0, 1), along (3, 0, -4)/5.
  const SurfacePoint s = rod.closest({0.013, 0, 0.996});
  EXPECT_NEAR(s.distance, 0.005, 1e-14);
  expect_vec(s.normal, {0.6, 0, -0.8});
  expect_vec(s.point, {0.01, 0, 1.0});
}

TEST(RodGeometry, BesideTheSide) {
  const SurfacePoint s = rod.closest({0, 0.012, 1.05});
  EXPECT_NEAR(s.distance, 0.002, 1e-14);
  expect_vec(s.normal, {0, 1, 0});
  expect_vec(s.point, {0, 0.01, 1.05});
}

TEST(RodGeometry, InsideIsNegativeTowardsTheNearestFace) {
  const SurfacePoint near_bottom = rod.closest({0, 0, 1.0005});
  EXPECT_NEAR(near_bottom.distance, -0.0005, 1e-14);
  expect_vec(near_bottom.normal, {0, 0, -1});
  const SurfacePoint near_side = rod.closest({0.0095, 0, 1.01});
  EXPECT_NEAR(near_side.distance, -0.0005, 1e-14);
  expect_vec(near_side.normal, {1, 0, 0});
}

TEST(RodGeometry, TiltedAxis) {
  // The same rod lying along +x: bottom disk at the origin facing -x.
  const Body side_rod = Body::rod({0, 0, 0}, {1, 0, 0}, 0.01);
  const SurfacePoint s = side_rod.closest({-0.002, 0.001, 0});
  EXPECT_NEAR(s.distance, 0.002, 1e-14);
  expect_vec(s.normal, {-1, 0, 0});
}

TEST(SphereGeometry, DistanceAndNormal) {
  const Body ball = Body::solid_sphere({1, 2, 3}, 0.5);
  const SurfacePoint s = ball.closest({1, 2.6, 3.8});  // 1.0 from the centre along (0, 0.6, 0.8)
  EXPECT_NEAR(s.distance, 0.5, 1e-14);
  expect_vec(s.normal, {0, 0.6, 0.8});
  expect_vec(s.point, {1, 2.3, 3.4});
}

// Cone with its tip at the origin, opening upwards, half-angle 30 degrees.
const Body cone = Body::cone({0, 0, 0}, {0, 0, 1}, M_PI / 6.0);

TEST(ConeGeometry, BesideTheSide) {
  // A point at radius s, height h: distance s cos(b) - h sin(b); normal (cos b, 0, -sin b).
  const double s = 0.02, h = 0.01, c = std::cos(M_PI / 6.0), sn = std::sin(M_PI / 6.0);
  const SurfacePoint p = cone.closest({s, 0, h});
  EXPECT_NEAR(p.distance, s * c - h * sn, 1e-14);
  expect_vec(p.normal, {c, 0, -sn});
  // The foot lies on the cone: radius = height * tan(b).
  EXPECT_NEAR(p.point.x, p.point.z * std::tan(M_PI / 6.0), 1e-14);
}

TEST(ConeGeometry, BelowTheTip) {
  const SurfacePoint p = cone.closest({0.001, 0, -0.002});
  EXPECT_NEAR(p.distance, std::sqrt(0.001 * 0.001 + 0.002 * 0.002), 1e-14);
  expect_vec(p.point, {0, 0, 0});
  expect_vec(p.normal, Vec3{0.001, 0, -0.002} * (1.0 / std::sqrt(5e-6)));
}

TEST(ConeGeometry, InsideIsNegative) {
  const SurfacePoint p = cone.closest({0.001, 0, 0.01});  // well inside: radius 0.001 < 0.01 tan 30
  EXPECT_LT(p.distance, 0.0);
  EXPECT_NEAR(p.distance, 0.001 * std::cos(M_PI / 6.0) - 0.01 * std::sin(M_PI / 6.0), 1e-14);
}

}  // namespace
}  // namespace intrude
