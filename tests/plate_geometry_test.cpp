// The plate (a box): distance, normal and closest point by hand for points facing each face,
// an edge, a corner and inside; the same for a plate tilted by 45 degrees, rotated by hand;
// its surface mesh; and the intruder placed with its lowest point at the start height.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/angles.hpp"
#include "geometry/body.hpp"
#include "geometry/body_mesh.hpp"
#include "io/scenario.hpp"
#include "protocol/intrusion.hpp"

#include "expect_vec.hpp"

namespace intrude {
namespace {

using test::expect_vec;

// 40 mm long (x), 20 mm wide (y), 4 mm thick (z), centred at (0, 0, 1), flat.
const Vec3 kCentre{0.0, 0.0, 1.0};
const Body flat = Body::plate(kCentre, {1, 0, 0}, {0, 0, 1}, {0.04, 0.02, 0.004});

struct Case {
  const char* name;
  Vec3 centre;      // grain centre in the plate's own frame, from its centre
  double distance;  // by hand
  Vec3 normal, point;
};

// Each worked by hand in the plate's frame (half sizes 0.02, 0.01, 0.002).
const Case kCases[] = {
    {"below the bottom face", {0.005, -0.003, -0.003}, 0.001, {0, 0, -1}, {0.005, -0.003, -0.002}},
    {"above the top face", {-0.01, 0.0, 0.005}, 0.003, {0, 0, 1}, {-0.01, 0.0, 0.002}},
    {"beyond the +x face", {0.023, 0.004, 0.001}, 0.003, {1, 0, 0}, {0.02, 0.004, 0.001}},
    {"beyond the -x face", {-0.021, 0.0, 0.0}, 0.001, {-1, 0, 0}, {-0.02, 0.0, 0.0}},
    {"beyond the +y face", {0.01, 0.0125, -0.0005}, 0.0025, {0, 1, 0}, {0.01, 0.01, -0.0005}},
    {"beyond the -y face", {0.0, -0.011, 0.0}, 0.001, {0, -1, 0}, {0.0, -0.01, 0.0}},
    // 3 mm out in x and 4 mm below the bottom +x edge: 5 mm along (3, 0, -4)/5.
    {"off the bottom +x edge", {0.023, 0.0, -0.006}, 0.005, {0.6, 0, -0.8}, {0.02, 0.0, -0.002}},
    // (2, 2, -1) mm from the (+x, +y, -z) corner: 3 mm along (2, 2, -1)/3.
    {"off the (+x, +y, -z) corner", {0.022, 0.012, -0.003}, 0.003, {2.0 / 3, 2.0 / 3, -1.0 / 3}, {0.02, 0.01, -0.002}},
    // Inside: 5 mm behind +x, 10 mm behind +y, 1.5 mm behind the bottom: the bottom is nearest.
    {"inside, nearest the bottom", {0.015, 0.0, -0.0005}, -0.0015, {0, 0, -1}, {0.015, 0.0, -0.002}},
    // Inside: 0.5 mm behind +x, 2 mm behind top and bottom: the +x face is nearest.
    {"inside, nearest the +x face", {0.0195, 0.0, 0.0}, -0.0005, {1, 0, 0}, {0.02, 0.0, 0.0}},
};

TEST(PlateGeometry, FlatPlateFacesEdgesCornersAndInside) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    const SurfacePoint s = flat.closest(kCentre + c.centre);
    EXPECT_NEAR(s.distance, c.distance, 1e-14);
    expect_vec(s.normal, c.normal);
    expect_vec(s.point, kCentre + c.point);
  }
}

// Tilted by beta = 45 degrees about its own y: own x = (c, 0, -s), own z = (s, 0, c), c = s =
// 1/sqrt(2). A point given in the plate's frame sits at centre + lx own_x + ly y + lz own_z.
TEST(PlateGeometry, TiltedPlateIsTheFlatOneRotated) {
  const double h = std::sqrt(0.5);
  const Body tilted = Body::plate(kCentre, {h, 0, -h}, {h, 0, h}, {0.04, 0.02, 0.004});
  auto world = [&](const Vec3& l) { return Vec3{h * l.x + h * l.z, l.y, -h * l.x + h * l.z}; };
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    const SurfacePoint s = tilted.closest(kCentre + world(c.centre));
    EXPECT_NEAR(s.distance, c.distance, 1e-14);
    // The normal is a difference of coordinates near 1 m over a few mm: 1e-16 m / 1e-3 m.
    expect_vec(s.normal, world(c.normal), 1e-12);
    expect_vec(s.point, kCentre + world(c.point));
  }
  // The bottom +x edge's grain, written out: (0.023, 0, -0.006) in the frame is
  // ((0.023 - 0.006) h, 0, (-0.023 - 0.006) h) from the centre; the normal (0.6, 0, -0.8)
  // turns to ((0.6 - 0.8) h, 0, (-0.6 - 0.8) h).
  const SurfacePoint s = tilted.closest(kCentre + Vec3{0.017 * h, 0.0, -0.029 * h});
  EXPECT_NEAR(s.distance, 0.005, 1e-14);
  expect_vec(s.normal, {-0.2 * h, 0.0, -1.4 * h}, 1e-12);
}

// The mesh: 8 corners, 12 triangles wound outwards, enclosing length x width x thickness
// (the divergence theorem over the triangles).
TEST(PlateGeometry, MeshIsTheClosedBox) {
  const double h = std::sqrt(0.5);
  for (const Body& b : {flat, Body::plate(kCentre, {h, 0, -h}, {h, 0, h}, {0.04, 0.02, 0.004})}) {
    const SurfaceMesh m = body_mesh(b, 1.0);
    ASSERT_EQ(m.points.size(), 8u);
    ASSERT_EQ(m.triangles.size(), 12u);
    double volume = 0.0;
    for (const auto& t : m.triangles) {
      const Vec3 a = m.points[t[0]] - b.origin, p = m.points[t[1]] - b.origin, q = m.points[t[2]] - b.origin;
      const Vec3 n = cross(p - a, q - a);
      EXPECT_GT(dot(n, (a + p + q) * (1.0 / 3.0)), 0.0);  // outward
      volume += dot(a, cross(p, q)) / 6.0;
    }
    EXPECT_NEAR(volume, 0.04 * 0.02 * 0.004, 1e-18);
    for (const Vec3& corner : m.points) EXPECT_NEAR(b.closest(corner).distance, 0.0, 1e-15);
  }
}

TEST(PlateGeometry, ExactAnglesAtQuarterTurns) {
  EXPECT_EQ(cos_sin_deg(-90.0).cos, 0.0);
  EXPECT_EQ(cos_sin_deg(-90.0).sin, -1.0);
  EXPECT_EQ(cos_sin_deg(180.0).cos, -1.0);
  EXPECT_EQ(cos_sin_deg(-180.0).sin, 0.0);
  EXPECT_EQ(cos_sin_deg(0.0).cos, 1.0);
  EXPECT_NEAR(cos_sin_deg(-45.0).sin, -std::sqrt(0.5), 3e-16);
}

// make_intruder puts the lowest corner at the start height, the centre above the start point;
// tilted by 30 degrees the +x end is the low one, hx sin 30 + hz cos 30 below the centre.
TEST(PlateGeometry, IntruderStartsWithItsLowestPointAtTheTip) {
  IntruderSpec spec;
  spec.shape = IntruderShape::plate;
  spec.length_m = 0.04;
  spec.width_m = 0.02;
  spec.thickness_m = 0.004;
  spec.attack_angle_deg = 30.0;
  const Body b = make_intruder(spec, {0.0, 0.0, 0.1});
  EXPECT_NEAR(b.origin.z, 0.1 + 0.02 * 0.5 + 0.002 * std::sqrt(0.75), 1e-15);
  EXPECT_NEAR(intruder_tip_z(spec, b), 0.1, 1e-15);
  expect_vec(b.side_axis, {std::sqrt(0.75), 0.0, -0.5}, 1e-15);
  double lowest = 1.0;
  for (const Vec3& p : body_mesh(b, 1.0).points) lowest = std::min(lowest, p.z);
  EXPECT_NEAR(lowest, 0.1, 1e-15);
  // The lowest edge is the bottom +x one, at x = hx cos 30 - hz sin 30: 1 mm under it, -z lies
  // between its two faces' normals, so the edge is nearest.
  const SurfacePoint below = b.closest({0.02 * std::sqrt(0.75) - 0.002 * 0.5, 0.0, 0.099});
  EXPECT_NEAR(below.distance, 0.001, 1e-12);
}

}  // namespace
}  // namespace intrude
