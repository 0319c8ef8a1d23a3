// The flow findings (analysis/flow_findings.hpp) on series with known answers: the largest
// dilation before t~ = 1, the peak of the fast grains' momentum, the exponent of a mean
// momentum falling as 1/t~, and where a near-surface v_z turns negative.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/flow_findings.hpp"

namespace intrude {
namespace {

TEST(FlowFindings, KnownSeriesGiveTheirNumbers) {
  FlowSeries s;
  s.v0_m_s = 1.0;
  const double phi0 = 0.61;
  for (int i = 1; i <= 200; ++i) {
    const double t = 0.01 * i;
    s.t_tilde.push_back(t);
    // Dilation 0.03 t (1 - t) + a little, largest at t = 0.5 (0.0075); after t = 1 compaction.
    s.annulus_phi.push_back(phi0 - 0.03 * t * (1.0 - t));
    // The fast grains' momentum rises to t = 0.9, then falls.
    s.fast_momentum.push_back(std::exp(-std::pow((t - 0.9) / 0.3, 2)));
    s.mean_moving_momentum.push_back(2e-4 / t);
  }
  const FlowFindings f = flow_findings(s, phi0);
  ASSERT_TRUE(f.max_dilation);
  EXPECT_NEAR(*f.max_dilation, 0.0075, 1e-6);
  EXPECT_NEAR(*f.max_dilation_t_tilde, 0.5, 0.011);
  ASSERT_TRUE(f.fast_momentum_peak_t_tilde);
  EXPECT_NEAR(*f.fast_momentum_peak_t_tilde, 0.9, 0.011);
  ASSERT_TRUE(f.mean_momentum_exponent);
  EXPECT_NEAR(f.mean_momentum_exponent->value, -1.0, 1e-9);
  EXPECT_DOUBLE_EQ(f.max_t_tilde, 2.0);
}

TEST(FlowFindings, SignChangeIsInterpolatedBetweenFrames) {
  const std::vector<double> t{0.7, 1.0, 1.3}, v{0.02, 0.01, -0.01};
  const auto c = sign_change_t_tilde(t, v);
  ASSERT_TRUE(c);
  EXPECT_NEAR(*c, 1.15, 1e-12);
  const std::vector<double> up{0.02, 0.01, 0.005};
  EXPECT_FALSE(sign_change_t_tilde(t, up));
}

TEST(FlowFindings, ShortRunsGiveNoExponent) {
  FlowSeries s;
  s.v0_m_s = 2.0;
  for (int i = 1; i <= 50; ++i) {
    s.t_tilde.push_back(0.02 * i);  // up to t~ = 1
    s.annulus_phi.push_back(0.6);
    s.fast_momentum.push_back(1.0);
    s.mean_moving_momentum.push_back(1.0);
  }
  EXPECT_FALSE(flow_findings(s, 0.61).mean_momentum_exponent);
}

}  // namespace
}  // namespace intrude
