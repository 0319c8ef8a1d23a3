// An intruder at rest feels the same contact force from a grain at the same overlap whichever
// of its surfaces the grain touches (bottom disk, rim edge, side), and a settled bed at rest
// weighs what its grains weigh.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/engine.hpp"
#include "io/scenario.hpp"
#include "protocol/intrusion.hpp"
#include "protocol/pour.hpp"

namespace intrude {
namespace {

const HertzHistoryLaw paper_law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};

// The load on a rod (bottom centre at the origin, radius 1 cm) from one grain of radius 1 mm
// whose centre is at `centre`, without gravity.
BodyLoad load_from_grain_at(const Vec3& centre) {
  Particles p;
  p.add({centre, {}, {}, 1e-3, 3000.0, 0});
  EngineSettings s;
  s.gravity = {};
  s.timestep_s = 1e-7;
  Engine<HertzHistoryLaw> engine(std::move(p), Domain{{-0.02, -0.02, -0.02}, {0.02, 0.02, 0.02}},
                                 {Body::rod({0, 0, 0}, {0, 0, 1}, 0.01)}, LawTable<HertzHistoryLaw>::uniform(paper_law, 1), s);
  engine.compute_forces();
  return engine.body_loads()[0];
}

TEST(IntruderContact, SameOverlapSameForceOnBottomRimAndSide) {
  const double overlap = 2e-6, d = 1e-3 - overlap;  // centre distance from the surface
  const double expected = std::sqrt(overlap * 1e-3) * 1e9 * overlap;  // k_n sqrt(R delta) delta, by hand
  const BodyLoad bottom = load_from_grain_at({0.004, 0.002, -d});
  const double c = std::sqrt(0.5);
  const BodyLoad rim = load_from_grain_at({0.01 + d * c, 0, -d * c});
  const BodyLoad side = load_from_grain_at({0, -(0.01 + d), 0.03});
  EXPECT_NEAR(norm(bottom.force), expected, 1e-9 * expected);
  EXPECT_NEAR(norm(rim.force), expected, 1e-9 * expected);
  EXPECT_NEAR(norm(side.force), expected, 1e-9 * expected);
  // Directions: the bottom is pushed up, the rim up and inwards along (-1, 0, 1)/sqrt 2, the side sideways.
  EXPECT_NEAR(bottom.force.z, expected, 1e-9 * expected);
  EXPECT_NEAR(rim.force.x, -expected * c, 1e-9 * expected);
  EXPECT_NEAR(rim.force.z, expected * c, 1e-9 * expected);
  EXPECT_NEAR(side.force.y, expected, 1e-9 * expected);
  EXPECT_EQ(bottom.contacts + rim.contacts + side.contacts, 3u);
}

// A small bed poured and settled by the real protocol: the floor and walls together carry the
// total weight of the grains within 0.5 % (averaged over 2 ms to smooth the last vibrations).
TEST(SettledBed, FloorAndWallsCarryTheWeight) {
  toml::table t = toml::parse(R"(
threads = 1
[container]
length_x = 0.02
length_y = 0.02
sides = "walls"
height = 0.05
[preparation]
bed_height = 0.01
method = "lattice"
insertion_packing = 0.35
[intruder]
diameter = 0.005
max_depth = 0.002
[run]
timestep = 2e-6
)");
  const Scenario sc = parse_scenario(t);
  const Container container = make_container(sc);
  SettledBed<HertzHistoryLaw> bed = pour_and_settle<HertzHistoryLaw>(sc, container, container.walls, {});
  double weight = 0.0;
  for (double m : bed.engine.particles().mass) weight += m * sc.gravity_m_s2;
  double carried = 0.0;
  const int steps = 1000;
  for (int k = 0; k < steps; ++k) {
    bed.engine.step();
    for (const BodyLoad& load : bed.engine.body_loads()) carried -= load.force.z;
  }
  carried /= steps;
  EXPECT_NEAR(carried, weight, 0.005 * weight);
  EXPECT_GT(bed.profile.phi_bulk, 0.5);
  EXPECT_LT(bed.profile.phi_bulk, 0.66);
}

}  // namespace
}  // namespace intrude
