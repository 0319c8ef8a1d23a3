// The force-curve analysis recovers alpha, the peak exponent and the crossover t~ of synthetic
// curves with known values and correlated noise, within the uncertainties it states; and the
// stated uncertainties are tight enough to mean something.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "analysis/curve_fits.hpp"
#include "analysis/force_analysis.hpp"
#include "synthetic_force.hpp"

namespace intrude {
namespace {

ForceAnalysisSettings paper_settings() {
  ForceAnalysisSettings s;  // D = 2 cm, d = 2 mm, rho = 3000, mu = 0.3, g = 9.81
  s.peak_search_depth_m = 0.005;
  s.peak_exclusion_m = 0.004;
  s.peak_fit_min_speed_m_s = 0.4;
  s.bed_depth_m = 0.14;  // alpha's window ends 2 D above the floor: at 0.1 m, the curves' end
  return s;
}

TEST(CurveFits, MovingAverageAndThroughOriginFit) {
  const std::vector<double> y{1, 2, 3, 4, 5};
  const std::vector<double> m = moving_average(y, 1);
  EXPECT_DOUBLE_EQ(m[0], 1.5);
  EXPECT_DOUBLE_EQ(m[2], 3.0);
  EXPECT_DOUBLE_EQ(m[4], 4.5);
  const std::vector<double> x{1, 2, 3, 4};
  const std::vector<double> line{2, 4, 6, 8};
  const Estimate k = fit_through_origin(x, line);
  EXPECT_DOUBLE_EQ(k.value, 2.0);
  EXPECT_NEAR(k.uncertainty, 0.0, 1e-12);
}

TEST(CurveFits, CorrelationTimeOfSmoothedNoise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::vector<double> white(20000);
  for (double& w : white) w = normal(rng);
  EXPECT_NEAR(correlation_time(white), 1.0, 0.1);
  // A moving average over 11 rows has an integrated correlation time of 11.
  const std::vector<double> smooth = moving_average(white, 5);
  EXPECT_NEAR(correlation_time(smooth), 11.0, 2.0);
}

TEST(CurveFits, PowerLawOfExactPoints) {
  const std::vector<double> v{0.5, 1.0, 2.0}, f{0.25 * 7.0, 7.0, 28.0};
  const auto fit = fit_power_law(v, f, {});
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->exponent, 2.0, 1e-12);
  EXPECT_NEAR(fit->prefactor(), 7.0, 1e-10);
}

// Over many noise realisations the stated one-sigma uncertainties must behave like ones: about
// 95% of the estimates within two of them of the truth, and pulls of unit size (neither
// understated nor inflated). The uncertainties must also be small enough to be useful.
struct Pulls {
  std::vector<double> values;
  void add(double estimate, double truth, double sigma) { values.push_back((estimate - truth) / sigma); }
  double within(double k) const {
    return static_cast<double>(std::count_if(values.begin(), values.end(), [k](double p) { return std::abs(p) <= k; })) /
           static_cast<double>(values.size());
  }
  double rms() const {
    double ss = 0.0;
    for (double p : values) ss += p * p;
    return std::sqrt(ss / static_cast<double>(values.size()));
  }
};

void expect_calibrated(const Pulls& p, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_GE(p.values.size(), 20u);
  EXPECT_GE(p.within(2.0), 0.85);
  EXPECT_GT(p.rms(), 0.5);
  EXPECT_LT(p.rms(), 1.5);
}

TEST(SyntheticStudy, RecoversAlphaExponentAndCrossoverWithinTheirUncertainty) {
  const ForceAnalysisSettings s = paper_settings();
  const test::SyntheticTruth truth;
  Pulls alpha, exponent, crossover, crossover_mean;
  double first_reach_sum = 0.0;
  int first_reach_count = 0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    SCOPED_TRACE(seed);
    std::vector<ForceTrace> traces;
    for (double v0 : {0.3, 0.6, 1.0, 1.6, 2.0}) traces.push_back(test::synthetic_trace(truth, s, v0, 100 * seed + static_cast<unsigned>(traces.size())));
    const ForceAnalysis a = analyze_forces(traces, s);

    ASSERT_TRUE(a.alpha);
    EXPECT_EQ(a.alpha_speed_m_s, 0.3);
    EXPECT_LT(a.alpha->alpha.uncertainty, 2.0);
    alpha.add(a.alpha->alpha.value, truth.alpha, a.alpha->alpha.uncertainty);
    // A line through the origin: the free fit finds no intercept beyond its uncertainty's reach.
    EXPECT_LT(std::abs(a.alpha->intercept_N.value), 4.0 * a.alpha->intercept_N.uncertainty + 0.05);
    ASSERT_TRUE(a.peak_law);
    const double n_unc = std::sqrt(a.peak_law->var_exponent);
    EXPECT_LT(n_unc, 0.15);
    exponent.add(a.peak_law->exponent, truth.peak_exponent, n_unc);

    for (const SpeedAnalysis& sp : a.speeds) {
      SCOPED_TRACE(sp.v0_m_s);
      // Below the fitted range the curve has no peak standing above the quasi-static rise.
      if (sp.v0_m_s >= s.peak_fit_min_speed_m_s) {
        EXPECT_NEAR(sp.peak_depth_m, truth.peak_depth_m, 0.3e-3);
      }
      // 2 m/s ends at t~ = 1.1 within the 10 cm: no quasi-static part of its own, no crossover.
      if (sp.v0_m_s > 1.7) {
        EXPECT_FALSE(sp.alpha_late);
        continue;
      }
      ASSERT_TRUE(sp.crossover);
      // At 0.3 m/s only t~ 0.65-1 of the decline lies below the peak's exclusion.
      EXPECT_LT(sp.crossover->crossover.uncertainty, sp.v0_m_s < 0.5 ? 1.0 : 0.1);
      crossover.add(sp.crossover->crossover.value, truth.crossover_t_tilde, sp.crossover->crossover.uncertainty);
      if (std::getenv("INTRUDE_TEST_VERBOSE")) {
        std::printf("v0 %.1f crossover pull %.2f (unc %.4f)\n", sp.v0_m_s, crossover.values.back(), sp.crossover->crossover.uncertainty);
      }
      ASSERT_TRUE(sp.first_reach_t_tilde);
      first_reach_sum += *sp.first_reach_t_tilde;
      ++first_reach_count;
    }
    ASSERT_TRUE(a.crossover_t_tilde);
    crossover_mean.add(a.crossover_t_tilde->value, truth.crossover_t_tilde, a.crossover_t_tilde->uncertainty);
  }
  expect_calibrated(alpha, "alpha");
  expect_calibrated(exponent, "peak exponent");
  expect_calibrated(crossover, "crossover per speed");
  expect_calibrated(crossover_mean, "crossover over the speeds");
  std::printf("pulls rms: alpha %.2f, exponent %.2f, crossover %.2f, mean crossover %.2f\n", alpha.rms(), exponent.rms(),
              crossover.rms(), crossover_mean.rms());
  // Where the smoothed ratio first comes within its noise of 1: near the crossover on average.
  EXPECT_NEAR(first_reach_sum / first_reach_count, truth.crossover_t_tilde, 0.1);
}

TEST(ForceAnalysis, CurveWithoutLevellingOffHasNoCrossover) {
  const ForceAnalysisSettings s = paper_settings();
  test::SyntheticTruth truth;
  const ForceTrace slow = test::synthetic_trace(truth, s, 0.3, 8);  // alpha comes from the slowest speed
  truth.max_depth_m = 0.05;  // at 2 m/s this ends at t~ = 0.55
  const ForceTrace traces[] = {slow, test::synthetic_trace(truth, s, 2.0, 7)};
  const ForceAnalysis a = analyze_forces(traces, s);
  ASSERT_TRUE(a.alpha);
  EXPECT_FALSE(a.speeds[1].alpha_late);
  EXPECT_FALSE(a.speeds[1].crossover);
}

TEST(ForceAnalysis, AlphaWindowStopsTwoRodDiametersAboveTheFloor) {
  ForceAnalysisSettings s = paper_settings();
  s.bed_depth_m = 0.09;  // the floor 9 cm below the surface: the window ends at 5 cm
  const test::SyntheticTruth truth;
  const ForceTrace traces[] = {test::synthetic_trace(truth, s, 0.3, 11)};
  const ForceAnalysis a = analyze_forces(traces, s);
  ASSERT_TRUE(a.alpha);
  EXPECT_LE(a.alpha->window_m.second, 0.05);
  EXPECT_GT(a.alpha->window_m.second, 0.0495);
  // It starts past the peak region: the peak's depth plus the exclusion, the next row.
  EXPECT_GT(a.alpha->window_m.first, a.speeds[0].peak_depth_m + s.peak_exclusion_m);
  EXPECT_LT(a.alpha->window_m.first, a.speeds[0].peak_depth_m + s.peak_exclusion_m + 1.5 * truth.row_depth_m);
}

// One realization deeper than the others (the campaign's realization_depth): below the depth
// they all reach the mean is the deep one alone, so a fast speed's crossover, which lies
// deeper, is found; alpha's window stops where every realization still reaches.
TEST(ForceAnalysis, ADeeperRealizationCarriesTheMeanBelowTheOthers) {
  const ForceAnalysisSettings s = paper_settings();
  test::SyntheticTruth deep, shallow;
  shallow.max_depth_m = 0.03;  // at 2 m/s t~ = 1 lies at 9 cm
  std::vector<ForceTrace> traces;
  for (double v0 : {0.3, 2.0}) {
    traces.push_back(test::synthetic_trace(deep, s, v0, 21));
    for (unsigned r = 1; r < 4; ++r) traces.push_back(test::synthetic_trace(shallow, s, v0, 21 + r, -3e-5 * r));
  }
  const ForceAnalysis a = analyze_forces(traces, s);
  ASSERT_EQ(a.speeds.size(), 2u);
  const SpeedAnalysis& fast = a.speeds[1];
  EXPECT_NEAR(fast.common_depth_m, 0.03 - 9e-5, 1e-12);
  EXPECT_NEAR(fast.mean.depth_m.back(), deep.max_depth_m, 1e-12);
  // Below the common depth the mean is the deep realization's own force.
  for (std::size_t i = 0; i < fast.mean.depth_m.size(); ++i) {
    if (fast.mean.depth_m[i] > fast.common_depth_m) {
      EXPECT_EQ(fast.mean.force_N[i], traces[4].force_N[i]) << "row " << i;
    }
  }
  ASSERT_TRUE(fast.crossover);
  EXPECT_NEAR(fast.crossover->crossover.value, deep.crossover_t_tilde, 3.0 * fast.crossover->crossover.uncertainty + 0.05);
  ASSERT_TRUE(a.alpha);
  EXPECT_LE(a.alpha->window_m.second, a.speeds[0].common_depth_m);
  EXPECT_EQ(a.speeds[0].realization_alpha.size(), 4u);
}

// Realizations of each speed (noise of their own, rows at other depths) are averaged before
// the peak is read, and their scatter gives the uncertainties: over many studies the peak
// exponent and alpha come out within them at the calibrated rate.
TEST(SyntheticStudy, RealizationsAverageAndTheirScatterIsTheUncertainty) {
  const ForceAnalysisSettings s = paper_settings();
  test::SyntheticTruth truth;
  truth.noise_N = 0.6;  // noisier rows, as in a small bed
  Pulls alpha, exponent;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    SCOPED_TRACE(seed);
    std::vector<ForceTrace> traces;
    for (double v0 : {0.3, 0.6, 1.0, 1.6, 2.0}) {
      for (unsigned r = 0; r < 4; ++r) {
        traces.push_back(test::synthetic_trace(truth, s, v0, 1000 * seed + 10 * r + static_cast<unsigned>(traces.size()),
                                               -3e-5 * r));
      }
    }
    const ForceAnalysis a = analyze_forces(traces, s);
    ASSERT_EQ(a.speeds.size(), 5u);
    EXPECT_EQ(a.speeds[0].realizations, 4);
    ASSERT_TRUE(a.alpha);
    ASSERT_EQ(a.speeds[0].realization_alpha.size(), 4u);
    alpha.add(a.alpha->alpha.value, truth.alpha, a.alpha->alpha.uncertainty);
    ASSERT_TRUE(a.peak_law);
    exponent.add(a.peak_law->exponent, truth.peak_exponent, std::sqrt(a.peak_law->var_exponent));
  }
  // Four realizations give a scatter-based uncertainty that is itself uncertain (3 degrees of
  // freedom): the pulls follow Student's t, whose rms is sqrt(3), and fewer lie within 2.
  for (const Pulls* p : {&alpha, &exponent}) {
    ASSERT_GE(p->values.size(), 20u);
    EXPECT_GE(p->within(2.0), 0.75);
    EXPECT_LT(p->rms(), 2.2);
    EXPECT_GT(p->rms(), 0.5);
  }
  std::printf("realizations: pulls rms alpha %.2f, exponent %.2f\n", alpha.rms(), exponent.rms());
}

TEST(CurveFits, LineWithInterceptAndMeanWithError) {
  const std::vector<double> x{0, 1, 2, 3, 4}, y{1, 3, 5, 7, 9};
  const LineFit f = fit_line(x, y);
  EXPECT_NEAR(f.slope.value, 2.0, 1e-12);
  EXPECT_NEAR(f.intercept.value, 1.0, 1e-12);
  EXPECT_NEAR(f.slope.uncertainty, 0.0, 1e-12);
  const std::vector<double> v{1.0, 2.0, 3.0, 6.0};
  const Estimate m = mean_and_error(v);
  EXPECT_DOUBLE_EQ(m.value, 3.0);
  // sample standard deviation sqrt(14/3), over sqrt(4)
  EXPECT_NEAR(m.uncertainty, std::sqrt(14.0 / 3.0) / 2.0, 1e-12);
}

}  // namespace
}  // namespace intrude
