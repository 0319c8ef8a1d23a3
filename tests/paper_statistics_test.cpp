// The paper's per-instant statistics as its captions define them, on grains placed by hand:
// Fig. 5a-c bins grains at r > D/2 by |v_z| (fast |v_z| > v0/10, slow v0/320 < |v_z| <= v0/80)
// with momentum m |v_z|; Fig. 5d's moving mass counts upward v_z > v0/320 only; the |v| versions
// and the far field beside them.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/paper_statistics.hpp"

namespace intrude {
namespace {

TEST(PaperStatistics, BinsAndMovingMassFollowTheCaptions) {
  const double D = 0.02, d = 0.002, v0 = 1.0, surface = 0.05;
  const Domain box{{-0.06, -0.06, 0.0}, {0.06, 0.06, 0.2}, {true, true, false}};
  Particles p;
  auto grain = [&](double x, double z, Vec3 v) { p.add({{x, 0.0, z}, v, {}, 0.5 * d, 3000.0, 0}); };
  grain(0.005, 0.02, {0.0, 0.0, 0.5});     // A: under the rod (r < D/2), rising
  grain(0.015, 0.02, {0.0, 0.0, -0.2});    // B: falling fast
  grain(-0.015, 0.02, {0.3, 0.0, 0.01});   // C: slow upward, fast sideways
  grain(0.02, 0.02, {0.0, 0.0, 0.002});   // D: below v0/320 = 0.003125
  grain(0.05, surface - 0.001, {0.0, 0.0, 0.004});  // E: far field (r > 2 D), at the surface, slow
  const double m = p.mass[0];
  const StatisticsGeometry g{{0.0, 0.0}, D, d, surface, 0.5 * d};
  const PaperStatistics s = paper_statistics(p, box, g, 0.03, v0);

  EXPECT_DOUBLE_EQ(s.moving_mass_kg, 3.0 * m);  // A, C, E: upward faster than v0/320; B falls
  EXPECT_DOUBLE_EQ(s.fast_count, 1.0);          // B
  EXPECT_DOUBLE_EQ(s.fast_momentum_kg_m_s, m * 0.2);
  EXPECT_DOUBLE_EQ(s.slow_count, 2.0);          // C (|v_z| = 0.01) and E (0.004)
  EXPECT_NEAR(s.slow_momentum_kg_m_s, m * (0.01 + 0.004), 1e-18);
  EXPECT_NEAR(s.mean_moving_momentum_kg_m_s, m * (0.2 + 0.01 + 0.004) / 3.0, 1e-18);
  // By speed: B and C are fast, E slow; every grain but D moves.
  EXPECT_DOUBLE_EQ(s.fast_count_speed, 2.0);
  EXPECT_NEAR(s.fast_momentum_speed_kg_m_s, m * (0.2 + std::hypot(0.3, 0.01)), 1e-18);
  EXPECT_DOUBLE_EQ(s.slow_count_speed, 1.0);
  EXPECT_DOUBLE_EQ(s.moving_mass_speed_kg, 4.0 * m);
  // The far field: E alone, both its surface layer and its moving mass.
  EXPECT_DOUBLE_EQ(s.far_moving_mass_kg, m);
  EXPECT_DOUBLE_EQ(s.far_surface_v_z_m_s, 0.004);
}

TEST(PaperStatistics, FarFieldRadiusIsAMinimumImageDistance) {
  const double D = 0.02, d = 0.002;
  const Domain box{{-0.03, -0.03, 0.0}, {0.03, 0.03, 0.2}, {true, true, false}};
  Particles p;
  // At (0.029, 0.029): r = 0.041 (its periodic images are farther), beyond a far radius of 0.025.
  p.add({{0.029, 0.029, 0.049}, {0.0, 0.0, 0.01}, {}, 0.5 * d, 3000.0, 0});
  StatisticsGeometry g{{0.0, 0.0}, D, d, 0.05, 0.5 * d};
  g.far_field_radius_m = 0.025;
  const PaperStatistics s = paper_statistics(p, box, g, 0.03, 1.0);
  EXPECT_DOUBLE_EQ(s.far_moving_mass_kg, p.mass[0]);
  g.far_field_radius_m = 0.045;  // r = 0.041: inside
  EXPECT_DOUBLE_EQ(paper_statistics(p, box, g, 0.03, 1.0).far_moving_mass_kg, 0.0);
}

}  // namespace
}  // namespace intrude
