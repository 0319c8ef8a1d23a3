// Realizations of a speed (protocol/realizations.hpp): the run plan names them and places their
// offsets on a grid of the periodic box; the bed's shift keeps every grain in the box and every
// pair's minimum-image separation; and a study with realizations writes one run each, the later
// ones to their own depth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/rng.hpp"
#include "io/scenario.hpp"
#include "protocol/realizations.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

Scenario with_realizations(int n) {
  toml::table t = toml::parse(R"(
[container]
length_x = 0.12
length_y = 0.08
[preparation]
bed_height = 0.08
[intruder]
max_depth = 0.04
speeds = [0.5, 2.0]
max_depths = [0.03, 0.04]
realizations = 4
realization_depth = 0.01
)");
  Scenario s = parse_scenario(t);
  s.intruder.realizations = n;
  return s;
}

TEST(Realizations, PlanGivesEachSpeedItsRealizationsOnAGrid) {
  const Scenario s = with_realizations(4);
  const std::vector<PlannedRun> plan = plan_runs(s);
  ASSERT_EQ(plan.size(), 8u);
  EXPECT_EQ(plan[0].dir, "v0.500");
  EXPECT_EQ(plan[1].dir, "v0.500_r1");
  EXPECT_EQ(plan[4].dir, "v2.000");
  // A 2 x 2 grid: half the box apart.
  EXPECT_DOUBLE_EQ(plan[1].offset_x_m, 0.06);
  EXPECT_DOUBLE_EQ(plan[1].offset_y_m, 0.0);
  EXPECT_DOUBLE_EQ(plan[2].offset_x_m, 0.0);
  EXPECT_DOUBLE_EQ(plan[2].offset_y_m, 0.04);
  EXPECT_DOUBLE_EQ(plan[3].offset_x_m, 0.06);
  EXPECT_DOUBLE_EQ(plan[3].offset_y_m, 0.04);
  // Each speed's own depth for the first, the realization depth for the others.
  EXPECT_DOUBLE_EQ(plan[0].max_depth_m, 0.03);
  EXPECT_DOUBLE_EQ(plan[4].max_depth_m, 0.04);
  EXPECT_DOUBLE_EQ(plan[5].max_depth_m, 0.01);
}

TEST(Realizations, ShiftKeepsGrainsInTheBoxAndTheirSeparations) {
  const Domain d{{-0.06, -0.04, 0.0}, {0.06, 0.04, 0.1}, {true, true, false}};
  Particles p;
  Rng rng(3);
  for (int k = 0; k < 200; ++k) {
    p.add({{rng.uniform(d.lo.x, d.hi.x), rng.uniform(d.lo.y, d.hi.y), rng.uniform(0.0, 0.1)}, {}, {}, 0.001, 3000.0, 0});
  }
  // Grains on the box's edges too.
  p.add({{d.lo.x, d.lo.y, 0.01}, {}, {}, 0.001, 3000.0, 0});
  p.add({{d.hi.x - 1e-15, d.hi.y - 1e-15, 0.01}, {}, {}, 0.001, 3000.0, 0});
  const Particles before = p;
  shift_bed(p, d, 0.06, 0.04);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.x[i], d.lo.x);
    EXPECT_LT(p.x[i], d.hi.x);
    EXPECT_GE(p.y[i], d.lo.y);
    EXPECT_LT(p.y[i], d.hi.y);
    EXPECT_EQ(p.z[i], before.z[i]);
    // The shift itself, up to a box length.
    const Vec3 moved = d.displacement(p.position(i), before.position(i));
    EXPECT_NEAR(moved.x, -0.06 + 0.12 * std::rint(0.06 / 0.12 + moved.x / 0.12), 1e-12);
  }
  for (std::size_t i = 0; i < p.size(); i += 7) {
    for (std::size_t j = i + 1; j < p.size(); j += 5) {
      EXPECT_NEAR(norm(d.displacement(p.position(i), p.position(j))), norm(d.displacement(before.position(i), before.position(j))), 1e-12);
    }
  }
}

}  // namespace
}  // namespace intrude
