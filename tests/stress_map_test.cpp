// The stress map of a plate's surface (geometry/plate_patches.hpp, protocol/stress_map.hpp):
// the patches tile the faces; a contact belongs to the patch under it; and the patches' mean
// forces and torques sum to the engine's load on the plate over the same steps to rounding
// (issue 29: "the facet stresses sum to the total force and torque").
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "geometry/plate_patches.hpp"
#include "geometry/solid_patches.hpp"
#include "protocol/stress_map.hpp"

namespace intrude {
namespace {

TEST(PlatePatches, TileTheFaces) {
  const Vec3 half{0.019, 0.0125, 0.0032};  // Li et al.'s 38 x 25 x 6.4 mm plate
  const PlatePatches grid(half, 0.004);
  double area = 0.0;
  for (const SurfacePatch& p : grid.patches()) area += p.area_m2;
  const double l = 0.038, w = 0.025, t = 0.0064;
  EXPECT_NEAR(area, 2.0 * (l * w + l * t + w * t), 1e-15);
  // By hand: +z face 38 / 4 -> 10 by 25 / 4 -> 6; +x face 25 / 4 -> 6 by 6.4 / 4 -> 2.
  int on_top = 0, on_end = 0;
  for (const SurfacePatch& p : grid.patches()) {
    on_top += p.face == 4;
    on_end += p.face == 0;
    // Outward: the centre lies on the face, the normal along it.
    EXPECT_NEAR(std::fabs(dot(p.centre, p.normal)), p.face < 2 ? half.x : (p.face < 4 ? half.y : half.z), 1e-15);
    // The corners wind counter-clockwise seen from outside.
    EXPECT_GT(dot(cross(p.corners[1] - p.corners[0], p.corners[3] - p.corners[0]), p.normal), 0.0);
  }
  EXPECT_EQ(on_top, 60);
  EXPECT_EQ(on_end, 12);
}

TEST(PlatePatches, AContactBelongsToThePatchUnderIt) {
  const Vec3 half{0.01, 0.005, 0.001};
  const PlatePatches grid(half, 0.005);  // the +-z faces: 4 by 2 patches of 5 mm
  // A point on the bottom face at (x, y) = (7, -2) mm lies in the patch whose centre is (7.5, -2.5) mm.
  const SurfacePatch& p = grid.patches()[grid.patch_of({0.007, -0.002, -0.001}, {0.0, 0.0, -1.0})];
  EXPECT_EQ(p.face, 5);
  EXPECT_NEAR(p.centre.x, 0.0075, 1e-15);
  EXPECT_NEAR(p.centre.y, -0.0025, 1e-15);
  // On the edge between +x and -z, the contact's normal decides: one face only.
  EXPECT_EQ(grid.patches()[grid.patch_of({0.01, 0.0, -0.001}, {0.8, 0.0, -0.6})].face, 0);
  EXPECT_EQ(grid.patches()[grid.patch_of({0.01, 0.0, -0.001}, {0.6, 0.0, -0.8})].face, 5);
}

// Sums the engine's load on body 0 over the steps, beside the stress map.
class LoadSum : public Probe {
 public:
  ProbeReads reads() const override { return ProbeReads::bodies; }
  void sample(const StateView& s) override {
    force += s.body_loads[0].force;
    torque += s.body_loads[0].torque;
    ++steps;
  }
  Vec3 force, torque;
  int steps = 0;
};

// Grains of radius r at `places`, spinning, pressed onto `body` at rest without gravity, for
// 200 steps of 0.1 us: they bounce off over the steps, so the load changes from step to step.
// The stress map's one window over those steps, and the engine's mean load on the body.
struct PressedGrains {
  StressWindow window;
  Vec3 mean_force, mean_torque;
};

PressedGrains press_grains(const Body& body, const std::vector<Vec3>& places, double r, SurfacePatches patches) {
  Particles p;
  for (const Vec3& c : places) p.add({c, {}, {0.0, 0.0, 30.0}, r, 3000.0, 0});
  EngineSettings s;
  s.gravity = {};
  s.timestep_s = 1e-7;
  Engine<HertzHistoryLaw> engine(std::move(p), Domain{{-0.02, -0.02, -0.02}, {0.02, 0.02, 0.02}}, {body},
                                 LawTable<HertzHistoryLaw>::uniform({1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false}, 1), s);
  engine.record_contacts_of(0);
  engine.compute_forces();
  StressMapProbe stress(0, std::move(patches), {{0.0, 200e-7}}, 1e-7);
  LoadSum total;
  const ProbeSchedule schedule[] = {{&stress, 1}, {&total, 1}};
  engine.run(200, schedule);
  EXPECT_EQ(stress.done().size(), 1u);
  return {stress.done().at(0), total.force * (1.0 / total.steps), total.torque * (1.0 / total.steps)};
}

// The patches' means sum to the engine's load over the same steps, to rounding.
void expect_sums_to_the_load(const PressedGrains& g, const std::string& what) {
  Vec3 force, torque;
  double contacts = 0.0;
  for (std::size_t k = 0; k < g.window.force_N.size(); ++k) {
    force += g.window.force_N[k];
    torque += g.window.torque_N_m[k];
    contacts += g.window.contacts[k];
  }
  ASSERT_GT(norm(g.mean_force), 1e-3) << what;
  EXPECT_EQ(g.window.steps, 200u) << what;
  EXPECT_NEAR(norm(force - g.mean_force), 0.0, 1e-12 * norm(g.mean_force)) << what;
  EXPECT_NEAR(norm(torque - g.mean_torque), 0.0, 1e-12 * norm(g.mean_torque)) << what;
  EXPECT_GT(contacts, 0.0) << what;
}

TEST(StressMap, PatchesSumToTheLoadOnThePlate) {
  // A tilted plate, grains pressed onto four of its faces and an edge.
  const double r = 5e-4;
  Body plate = Body::plate({0, 0, 0}, {std::cos(0.3), 0.0, -std::sin(0.3)}, {std::sin(0.3), 0.0, std::cos(0.3)}, {0.01, 0.006, 0.002});
  const Vec3 x = plate.side_axis, y = plate.own_y(), z = plate.axis;
  const std::vector<Vec3> places = {z * (0.001 + 0.9 * r) + x * 0.003, z * -(0.001 + 0.9 * r) - y * 0.002, x * (0.005 + 0.9 * r),
                                    y * -(0.003 + 0.9 * r) + x * 0.001,
                                    (x * 1.0 + z * 1.0) * (1.0 / std::sqrt(2.0)) * (0.9 * r) + x * 0.005 + z * 0.001};
  const PlatePatches grid(plate.half_size, 0.002);
  const PressedGrains g = press_grains(plate, places, r, grid.as_set());
  expect_sums_to_the_load(g, "plate");
  // The patches that feel a force are those the grains touch (4 faces), not the others.
  int loaded_faces = 0;
  for (int face = 0; face < 6; ++face) {
    double f = 0.0;
    for (std::size_t k = 0; k < g.window.force_N.size(); ++k) {
      if (grid.patches()[k].face == face) f += norm(g.window.force_N[k]);
    }
    loaded_faces += f > 0.0;
  }
  EXPECT_EQ(loaded_faces, 4);
}

// A rod's and a sphere's stress patches (geometry/solid_patches.hpp): a contact belongs to the
// face its normal points out of most and to the cell under it, and, as for the plate, the
// patches' means sum to the load on the body over the same steps.
TEST(SolidStressPatches, AContactBelongsToTheCellUnderIt) {
  const SurfacePatches rod = rod_stress_patches(0.01, 0.03, 0.004);  // 3 rings (2.5 rounded), 16 sectors, 8 bands
  // On the bottom at radius 7 mm, azimuth 45 degrees: the outer ring (6.67 to 10 mm), sector 2.
  const SurfacePatch& b = rod.patches[rod.patch_of({0.007 * M_SQRT1_2, 0.007 * M_SQRT1_2, 0.0}, {0.0, 0.0, -1.0})];
  EXPECT_EQ(b.face, 0);
  EXPECT_NEAR(std::atan2(b.centre.y, b.centre.x), 2.5 * 2.0 * M_PI / 16.0, 1e-12);
  EXPECT_GT(std::hypot(b.centre.x, b.centre.y), 0.005);
  // On the side 11 mm up, azimuth -90: the band from 7.5 to 11.25 mm, the sector at 270.
  const SurfacePatch& side = rod.patches[rod.patch_of({0.0, -0.01, 0.011}, {0.0, -1.0, 0.0})];
  EXPECT_EQ(side.face, 1);
  EXPECT_NEAR(side.centre.z, 0.009375, 1e-15);
  EXPECT_NEAR(std::atan2(side.centre.y, side.centre.x), -M_PI / 2.0 + M_PI / 16.0, 1e-12);
  // The rim: a normal more down than sideways is the bottom's, the other way the side's; above
  // the cut, the top band.
  EXPECT_EQ(rod.patches[rod.patch_of({0.01, 0.0, 0.0}, {0.6, 0.0, -0.8})].face, 0);
  EXPECT_EQ(rod.patches[rod.patch_of({0.01, 0.0, 0.0}, {0.8, 0.0, -0.6})].face, 1);
  EXPECT_NEAR(rod.patches[rod.patch_of({0.01, 0.0, 0.5}, {1.0, 0.0, 0.0})].centre.z, 0.03 - 0.001875, 1e-15);
  const SurfacePatches sphere = sphere_stress_patches(0.01, 0.004);  // 8 zones, 16 sectors
  const Vec3 n{std::sin(0.3) * std::cos(1.0), std::sin(0.3) * std::sin(1.0), -std::cos(0.3)};  // 0.3 rad from the bottom pole
  const SurfacePatch& z = sphere.patches[sphere.patch_of(n * 0.01, n)];
  EXPECT_NEAR(z.centre.z, -0.01 * 0.5 * (1.0 + std::cos(M_PI / 8.0)), 1e-15);  // the first zone, its mean height
  EXPECT_NEAR(std::atan2(z.centre.y, z.centre.x), 2.5 * 2.0 * M_PI / 16.0, 1e-12);  // 1 rad lies in sector 2
}

TEST(StressMap, RodAndSpherePatchesSumToTheirLoad) {
  const double r = 5e-4;
  for (const bool sphere : {false, true}) {
    const Body body = sphere ? Body::solid_sphere({0, 0, 0}, 0.006) : Body::rod({0, 0, 0}, {0.0, 0.0, 1.0}, 0.006);
    // Grains under the body, at its side, and (the rod) at its rim, from below more than from
    // the side (its bottom's, however it bounces).
    const std::vector<Vec3> places =
        sphere ? std::vector<Vec3>{{0.0, 0.0, -(0.006 + 0.9 * r)}, {0.006 + 0.9 * r, 0.0, 0.0}, Vec3{0.0, -0.8, -0.6} * (0.006 + 0.9 * r)}
               : std::vector<Vec3>{{0.002, 0.001, -0.9 * r}, {0.0, 0.006 + 0.9 * r, 0.004}, {0.006 + 0.4 * r, 0.0, -0.75 * r}};
    const std::string what = sphere ? "sphere" : "rod";
    const PressedGrains g =
        press_grains(body, places, r, sphere ? sphere_stress_patches(0.006, 0.002) : rod_stress_patches(0.006, 0.01, 0.002));
    expect_sums_to_the_load(g, what);
    int loaded = 0;
    for (const Vec3& f : g.window.force_N) loaded += norm(f) > 0.0;
    EXPECT_EQ(loaded, 3) << what;  // one patch per grain
  }
}

}  // namespace
}  // namespace intrude
