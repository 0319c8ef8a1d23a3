#pragma once
// The dynamic intruder's analysis: Katsuragi & Durian's stopping law (Nature Phys. 3, 420,
// 2007) fitted to a trajectory, and integrated back, and the energy balance of a run.
//
//   m z'' = m g + F_applied - F_grains,   F_grains = k z + m z'^2 / d1   (z: depth, down)
//
// The grains' force is linear in the two unknowns (k and m/d1), so the fit is linear least
// squares of the measured force against z and m z'^2 over the rows in contact (z > 0) up to
// the stop. Integrating the fitted law from the run's start gives its penetration depth and
// stopping time, to be compared with the run's own.
#include <optional>
#include <vector>

namespace intrude {

struct PenetrationTrace {
  std::vector<double> time_s, depth_m, speed_m_s, force_z_N;  // force.csv rows; depth below the surface
  std::vector<double> contacts;                                 // mean touching grains per row (may be empty)
};

struct KatsuragiDurianFit {
  double k_N_m = 0.0, k_uncertainty_N_m = 0.0;
  double d1_m = 0.0, d1_uncertainty_m = 0.0;
  double rms_residual_N = 0.0;
  int rows = 0;
};

// Fits the rows with depth > 0 and time <= until_time_s (the stop). Empty when fewer than 3
// rows are in contact or the drag term comes out non-positive (no finite d1).
std::optional<KatsuragiDurianFit> fit_katsuragi_durian(const PenetrationTrace& trace, double mass_kg,
                                                       double until_time_s);

struct PenetrationOutcome {
  double depth_m = 0.0;   // where the speed first falls below 1 % of the reference speed
  double time_s = 0.0;    // since the start
  bool stopped = false;
};

// Integrates the law from depth z0 (negative above the surface, where the grains exert no
// force) at downward speed v0, under gravity g and the applied force, until the speed first
// falls below 1 % of the reference: v0 when v0 > 0 (free flight), else the peak speed.
// With `path`, every point (time, depth, speed) at the given spacing in time is appended.
struct PenetrationPoint {
  double time_s, depth_m, speed_m_s;
};
PenetrationOutcome integrate_katsuragi_durian(double mass_kg, double gravity_m_s2, double applied_force_N,
                                              double k_N_m, double d1_m, double z0_m, double v0_m_s,
                                              double max_time_s, std::vector<PenetrationPoint>* path = nullptr,
                                              double path_interval_s = 1e-4);

// The work done by the grains on the intruder, sum of F_z dz over the rows from z_start.
double grain_work_J(const PenetrationTrace& trace, double start_depth_m, double until_time_s);

// Least-squares slope of log(y) against log(x) (Uehara's depth against H), with its standard
// error; empty with fewer than 2 points.
struct LogSlope {
  double slope = 0.0, uncertainty = 0.0, prefactor = 0.0;
};
std::optional<LogSlope> log_log_slope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace intrude
