#pragma once
// Force curves with known answers for testing the analysis: F_z = alpha mu rho g D^2 z late,
// F / F_z = 1 + s (t_c - t~) before the crossover t_c, a peak of height F_z(z_peak) + A v0^n
// at small depth, and noise correlated over about half a grain diameter of travel (like DEM
// force rows).
#include <cmath>
#include <random>
#include <vector>

#include "analysis/force_analysis.hpp"

namespace intrude::test {

struct SyntheticTruth {
  double alpha = 35.0;
  double crossover_t_tilde = 1.0;
  double decline_slope = 1.2;
  double peak_prefactor = 10.0;  // N s^2 / m^2
  double peak_exponent = 2.0;
  double peak_depth_m = 0.0012;
  double noise_N = 0.15;
  double max_depth_m = 0.1;
  double row_depth_m = 1e-4;
};

// `depth_offset_m` shifts the rows (a realization whose tip started at another height).
inline ForceTrace synthetic_trace(const SyntheticTruth& truth, const ForceAnalysisSettings& s, double v0, unsigned seed,
                                  double depth_offset_m = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const std::size_t n = static_cast<std::size_t>(std::lround(truth.max_depth_m / truth.row_depth_m));
  const std::size_t smooth = 5;  // noise correlated over 2 * 5 + 1 rows (about d/2)
  std::vector<double> white(n + 2 * smooth);
  for (double& w : white) w = normal(rng);
  const double peak =
      truth.alpha * s.fz_scale() * truth.peak_depth_m + truth.peak_prefactor * std::pow(v0, truth.peak_exponent);
  const double bump_width = 0.6e-3;
  auto base = [&](double z) {
    const double t = s.t_tilde(z, v0);
    return truth.alpha * s.fz_scale() * z * (1.0 + truth.decline_slope * std::max(0.0, truth.crossover_t_tilde - t));
  };
  ForceTrace trace;
  trace.v0_m_s = v0;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = static_cast<double>(i + 1) * truth.row_depth_m + depth_offset_m;
    // The bump tops the base up to exactly F_z + A v0^n at the peak depth.
    const double bump = std::exp(-0.5 * std::pow((z - truth.peak_depth_m) / bump_width, 2));
    double noise = 0.0;
    for (std::size_t k = 0; k <= 2 * smooth; ++k) noise += white[i + k];
    noise *= truth.noise_N / std::sqrt(2.0 * smooth + 1.0);
    trace.depth_m.push_back(z);
    trace.time_s.push_back(z / v0);
    trace.force_N.push_back(base(z) + (peak - base(truth.peak_depth_m)) * bump + noise);
  }
  return trace;
}

}  // namespace intrude::test
