#pragma once
// `intrude fit`: the constants of the intrusion model (analysis/intrusion_model.hpp) from the
// analyses of finished studies (docs/predictor.md gives each step).
#include <optional>
#include <span>
#include <vector>

#include "analysis/curve_fits.hpp"
#include "analysis/intrusion_model.hpp"

namespace intrude {

// One speed's mean curve as `intrude analyze` writes it (analysis/force_curves.csv).
struct ModelFitCurve {
  double v0_m_s = 0.0;
  std::vector<double> depth_m, t_tilde, force_smoothed_N, f_over_fz;  // f_over_fz nan where excluded
};

// One speed's numbers from analysis/summary.json.
struct ModelFitSpeed {
  double v0_m_s = 0.0;
  Estimate peak_force_N;
  double peak_depth_m = 0.0;
  double peak_quasi_static_N = 0.0;
  std::optional<Estimate> crossover_t_tilde;
};

struct ModelFitStudy {
  ModelGrains grains;
  double diameter_m = 0.02, gravity_m_s2 = 9.81;
  double peak_fit_min_speed_m_s = 0.0;  // the analysis's: slower peaks are not inertial
  Estimate alpha;
  std::vector<ModelFitSpeed> speeds;
  std::vector<ModelFitCurve> curves;
};

// Throws InputError (key "STUDY_DIR") when the studies hold no alpha or no crossover, or
// their grains differ.
IntrusionModel fit_intrusion_model(std::span<const ModelFitStudy> studies);

}  // namespace intrude
