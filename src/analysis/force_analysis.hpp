#pragma once
// The paper's force-curve analysis over a set of constant-speed runs (or measured traces):
// smoothing, the initial peak, alpha in F_z = alpha mu rho_g g D^2 z from the late
// quasi-static part, F/F_z against t~ = (z / v0) sqrt(g / D) with the peak excluded, the
// crossover t~ per speed, the power law of peak force against speed, and v_c.
#include <optional>
#include <span>
#include <vector>

#include "analysis/curve_fits.hpp"

namespace intrude {

struct ForceTrace {
  double v0_m_s = 0.0;
  std::vector<double> time_s, depth_m, force_N;  // rows in order of depth
};

struct ForceAnalysisSettings {
  double rod_diameter_m = 0.02;
  double grain_diameter_m = 0.002;
  double grain_density_kg_m3 = 3000.0;
  double friction = 0.3;
  double gravity_m_s2 = 9.81;
  double smoothing_depth_m = 0.002;        // moving average over this much travel
  double peak_smoothing_depth_m = 0.0005;  // the peak is read off a lighter smoothing
  double peak_search_depth_m = 0.01;       // the peak lies above this depth
  double peak_exclusion_m = 0.004;         // F/F_z starts this far below the peak
  double alpha_min_t_tilde = 1.2;
  double alpha_min_window_m = 0.01;
  double peak_fit_min_speed_m_s = 0.4;

  // mu rho_g g D^2: F_z = alpha * this * depth.
  double fz_scale() const { return friction * grain_density_kg_m3 * gravity_m_s2 * rod_diameter_m * rod_diameter_m; }
  double t_tilde(double depth_m, double v0_m_s) const;
};

struct SpeedAnalysis {
  double v0_m_s = 0.0;
  Estimate peak_force_N;
  double peak_depth_m = 0.0;
  std::optional<Estimate> alpha;                      // none when the late part is too short
  std::optional<std::pair<double, double>> alpha_window_m;
  std::optional<HingeFit> crossover;                  // none when F/F_z never levels off
  std::optional<double> first_reach_t_tilde;          // first smoothed F/F_z <= 1 + noise
  std::vector<double> t_tilde, force_smoothed_N, f_over_fz;  // per row; f_over_fz nan where excluded
  std::vector<bool> peak_excluded;
};

struct ForceAnalysis {
  std::vector<SpeedAnalysis> speeds;
  std::optional<Estimate> alpha;       // weighted over the speeds that give one
  std::optional<PowerLawFit> peak_law; // speeds >= peak_fit_min_speed
  std::optional<Estimate> crossover_t_tilde;
  std::optional<Estimate> v_c_m_s;     // where the peak law meets F_z one grain diameter deep
};

ForceAnalysis analyze_forces(std::span<const ForceTrace> traces, const ForceAnalysisSettings& settings);

// The smoothed force of a speed at a depth (linear interpolation; nan outside the trace).
double smoothed_force_at(const ForceTrace& trace, const SpeedAnalysis& speed, double depth_m);

}  // namespace intrude
