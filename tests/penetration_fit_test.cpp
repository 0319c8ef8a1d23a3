// Katsuragi & Durian's law: the integrator against its closed-form limits, and the fit
// recovering the constants of a trajectory made from known ones.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/penetration_fit.hpp"

namespace intrude {
namespace {

TEST(KatsuragiDurian, DragAloneStopsWhereTheExponentialSays) {
  // k = 0, g = 0: v = v0 exp(-z/d1), so 1 % of v0 at z = d1 ln 100, t = (d1/v0)(100 - 1).
  const double d1 = 0.01, v0 = 2.0;
  const PenetrationOutcome o = integrate_katsuragi_durian(0.1, 0.0, 0.0, 0.0, d1, 0.0, v0, 10.0);
  ASSERT_TRUE(o.stopped);
  EXPECT_NEAR(o.depth_m, d1 * std::log(100.0), 1e-4 * d1);
  EXPECT_NEAR(o.time_s, d1 / v0 * 99.0, 1e-3 * d1 / v0 * 99.0);
}

TEST(KatsuragiDurian, SpringAloneStopsAtTheQuarterPeriod) {
  // d1 -> infinity, g = 0: z = (v0/w) sin wt, v = v0 cos wt, w = sqrt(k/m); 1 % at cos wt = 0.01.
  const double m = 0.05, k = 500.0, v0 = 1.0, w = std::sqrt(k / m);
  const PenetrationOutcome o = integrate_katsuragi_durian(m, 0.0, 0.0, k, 1e12, 0.0, v0, 1.0);
  ASSERT_TRUE(o.stopped);
  EXPECT_NEAR(o.time_s, std::acos(0.01) / w, 1e-4 / w);
  EXPECT_NEAR(o.depth_m, v0 / w * std::sin(std::acos(0.01)), 1e-5 * v0 / w);
}

TEST(KatsuragiDurian, FitRecoversTheConstantsOfItsOwnLawAndGivesBackTheStop) {
  const double m = 0.066, g = 9.81, k = 120.0, d1 = 0.02, v0 = 3.0;
  std::vector<PenetrationPoint> path;
  const PenetrationOutcome truth = integrate_katsuragi_durian(m, g, 0.0, k, d1, 0.0, v0, 1.0, &path, 1e-5);
  ASSERT_TRUE(truth.stopped);
  PenetrationTrace trace;
  for (const PenetrationPoint& p : path) {
    trace.time_s.push_back(p.time_s);
    trace.depth_m.push_back(p.depth_m);
    trace.speed_m_s.push_back(p.speed_m_s);
    trace.force_z_N.push_back(p.depth_m > 0.0 ? k * p.depth_m + m * p.speed_m_s * p.speed_m_s / d1 : 0.0);
  }
  const auto fit = fit_katsuragi_durian(trace, m, truth.time_s);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->k_N_m, k, 1e-6 * k);
  EXPECT_NEAR(fit->d1_m, d1, 1e-6 * d1);
  const PenetrationOutcome back = integrate_katsuragi_durian(m, g, 0.0, fit->k_N_m, fit->d1_m, 0.0, v0, 1.0);
  EXPECT_NEAR(back.depth_m, truth.depth_m, 1e-5 * truth.depth_m);
  EXPECT_NEAR(back.time_s, truth.time_s, 1e-4 * truth.time_s);
}

TEST(KatsuragiDurian, WorkOfAConstantForceIsForceTimesDepth) {
  PenetrationTrace t{{0.1, 0.2, 0.3}, {0.001, 0.002, 0.003}, {1, 1, 1}, {2.0, 2.0, 2.0}};
  EXPECT_NEAR(grain_work_J(t, 0.0, 1.0), 2.0 * 0.003, 1e-15);
  EXPECT_NEAR(grain_work_J(t, 0.0, 0.2), 2.0 * 0.002, 1e-15);
}

TEST(LogLogSlope, RecoversAPowerLaw) {
  std::vector<double> x{0.01, 0.03, 0.1, 0.3}, y;
  for (double v : x) y.push_back(0.2 * std::cbrt(v));
  const auto s = log_log_slope(x, y);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->slope, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(s->prefactor, 0.2, 1e-12);
}

}  // namespace
}  // namespace intrude
