#pragma once
// The paper's force-curve analysis over a set of constant-speed runs (or measured traces),
// several realizations per speed allowed (the rod at other places in the same periodic bed):
// each speed's mean curve and its smoothing, the initial peak, alpha in
// F_z = alpha mu rho_g g D^2 z from the slowest speed's force past its peak, F/F_z against
// t~ = (z / v0) sqrt(g / D) with the peak excluded, the crossover t~ per speed, and the power
// law of the peak force (less its quasi-static part) against speed. docs/analysis.md gives the
// definitions and the paper's words for each.
#include <cmath>
#include <optional>
#include <utility>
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
  double peak_exclusion_m = 0.004;         // the peak region ends this far below the peak
  // alpha: the slowest speed's force from the end of its peak region down to the deepest
  // depth that stays floor_clearance above the floor (the bed's depth below the surface).
  double bed_depth_m = INFINITY;
  double floor_clearance_m = 0.04;         // 2 D
  double alpha_min_window_m = 0.01;
  // The per-speed diagnostic alpha, from each speed's own late part.
  double alpha_min_t_tilde = 1.2;
  double peak_fit_min_speed_m_s = 0.4;

  // mu rho_g g D^2: F_z = alpha * this * depth.
  double fz_scale() const { return friction * grain_density_kg_m3 * gravity_m_s2 * rod_diameter_m * rod_diameter_m; }
  double t_tilde(double depth_m, double v0_m_s) const;
};

// alpha of one force curve: through the origin, and the free line's slope and intercept
// beside it.
struct AlphaFit {
  Estimate alpha;
  Estimate alpha_free;     // the free line's slope over mu rho_g g D^2
  Estimate intercept_N;    // the free line's force at depth 0
  std::pair<double, double> window_m;
};

struct SpeedAnalysis {
  double v0_m_s = 0.0;
  int realizations = 1;
  // The mean curve over the realizations, on the deepest one's depths: at each depth the mean
  // of those that reach it, so below common_depth_m (where they all reach) over fewer.
  ForceTrace mean;
  double common_depth_m = INFINITY;
  Estimate peak_force_N;             // uncertainty: the realizations' scatter at the peak
  double peak_depth_m = 0.0;
  double peak_quasi_static_N = 0.0;  // alpha mu rho_g g D^2 z at the peak's depth
  std::optional<AlphaFit> alpha_fit;                  // the mean curve's, over the study's window
  std::vector<double> realization_alpha;              // each realization's, over the same window
  std::optional<Estimate> alpha_late;                 // diagnostic: t~ >= alpha_min_t_tilde
  std::optional<HingeFit> crossover;                  // none when F/F_z never levels off
  std::optional<double> first_reach_t_tilde;          // first smoothed F/F_z <= 1 + noise
  std::vector<double> t_tilde, force_smoothed_N, f_over_fz;  // per row of the mean; f_over_fz nan where excluded
  std::vector<bool> peak_excluded;
};

struct ForceAnalysis {
  std::vector<SpeedAnalysis> speeds;   // ascending speed
  std::optional<AlphaFit> alpha;       // the slowest speed's; uncertainty from its realizations
  double alpha_speed_m_s = 0.0;
  std::optional<PowerLawFit> peak_law; // F_peak - F_qs = A v0^n over speeds >= peak_fit_min_speed
  std::optional<Estimate> crossover_t_tilde;
  double v_c_m_s = 0.0;                // the paper's definition, sqrt(2 g d)
  // A study with runs still to come: the speeds that miss a realization are not analysed, and
  // a number that would use one of them is pending rather than fitted from fewer runs.
  std::vector<double> pending_speeds;  // ascending
  bool alpha_pending = false;          // the slowest speed is pending: alpha, and all that needs it
  bool peak_law_pending = false;
  bool crossover_pending = false;      // the crossover weighted over the speeds
};

// Traces of the same v0 are realizations of one speed. `pending_speeds`: speeds of the study
// whose realizations are not all there yet (their traces, if any, are left out).
ForceAnalysis analyze_forces(std::span<const ForceTrace> traces, const ForceAnalysisSettings& settings,
                             std::span<const double> pending_speeds = {});

// The smoothed force of a speed's mean curve at a depth (linear interpolation; nan outside it).
double smoothed_force_at(const SpeedAnalysis& speed, double depth_m);

}  // namespace intrude
