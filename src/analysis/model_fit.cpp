#include "analysis/model_fit.hpp"


#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace intrude {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kShallowestPeakDepthPerGrain = 0.05;  // see fit_intrusion_model

bool same_grains(const ModelGrains& a, const ModelGrains& b) {
  auto close = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(std::abs(x), std::abs(y)); };
  return close(a.friction, b.friction) && close(a.density_kg_m3, b.density_kg_m3) && close(a.diameter_m, b.diameter_m);
}

PredictionQuery query_of(const ModelFitStudy& st, double v0) {
  PredictionQuery q;
  q.speed_m_s = v0, q.diameter_m = st.diameter_m, q.gravity_m_s2 = st.gravity_m_s2;
  return q;
}

// m of F / F_z = (t~_c / t~)^m before t~_c: log(F / F_z) against log(t~_c / t~) through the
// origin over each curve's rows before t~_c, less the current model's impact transient.
Estimate fit_collapse_exponent(std::span<const ModelFitStudy> studies, const IntrusionModel& current) {
  const double crossover = current.constants.crossover_t_tilde.value;
  std::vector<Estimate> per_curve;
  for (const ModelFitStudy& st : studies) {
    const double fz_scale = current.constants.alpha.value * st.grains.friction * st.grains.density_kg_m3 * st.gravity_m_s2 *
                            st.diameter_m * st.diameter_m;
    for (const ModelFitCurve& c : st.curves) {
      const PredictionQuery q = query_of(st, c.v0_m_s);
      std::vector<double> x, y;
      for (std::size_t i = 0; i < c.t_tilde.size(); ++i) {
        if (!std::isfinite(c.f_over_fz[i]) || !(c.t_tilde[i] > 0.0) || c.t_tilde[i] >= crossover) continue;
        const double transient = rod_force_parts(current, q, c.depth_m[i]).transient_N / (fz_scale * c.depth_m[i]);
        const double ratio = c.f_over_fz[i] - transient;
        if (!(ratio > 0.0)) continue;
        x.push_back(std::log(crossover / c.t_tilde[i]));
        y.push_back(std::log(ratio));
      }
      if (x.size() >= 8) per_curve.push_back(fit_through_origin(x, y));
    }
  }
  const Estimate m = weighted_mean(per_curve);
  return std::isfinite(m.value) ? m : Estimate{0.0, kNaN};
}

// The peak law over the speeds whose peak is inertial, pooled over studies as
// (F_peak - F_z(z_p)) / (rho_g D^2) against v0.
void fit_peak_law(std::span<const ModelFitStudy> studies, ModelConstants& c) {
  std::vector<double> v, y, y_unc;
  auto collect = [&](bool inertial_only) {
    v.clear(), y.clear(), y_unc.clear();
    for (const ModelFitStudy& st : studies) {
      const double scale = st.grains.density_kg_m3 * st.diameter_m * st.diameter_m;
      for (const ModelFitSpeed& sp : st.speeds) {
        if (inertial_only && sp.v0_m_s < st.peak_fit_min_speed_m_s) continue;
        const double excess = sp.peak_force_N.value - sp.peak_quasi_static_N;
        if (!(excess > 0.0)) continue;
        v.push_back(sp.v0_m_s);
        y.push_back(excess / scale);
        y_unc.push_back(sp.peak_force_N.uncertainty / scale);
      }
    }
  };
  collect(true);
  if (v.empty()) collect(false);
  std::vector<double> distinct = v;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() >= 2) {
    if (const auto law = fit_power_law(v, y, y_unc)) {
      c.peak_exponent = {law->exponent, std::sqrt(law->var_exponent)};
      c.peak_prefactor = {law->prefactor(), law->prefactor() * std::sqrt(law->var_log_prefactor)};
      return;
    }
  }
  // One speed: the paper's exponent 2, the prefactor from the mean.
  c.peak_exponent = {2.0, kNaN};
  c.peak_exponent_assumed = true;
  std::vector<double> a;
  for (std::size_t i = 0; i < v.size(); ++i) a.push_back(y[i] / (v[i] * v[i]));
  c.peak_prefactor = a.empty() ? Estimate{0.0, kNaN} : mean_and_error(a);
}

// Mean squared misfit of the model to the smoothed curves below z_p, each curve normalised by
// its mean square force so that every speed counts alike.
double misfit(std::span<const ModelFitStudy> studies, const IntrusionModel& model, const ModelFitCurve* only = nullptr) {
  double total = 0.0;
  for (const ModelFitStudy& st : studies) {
    for (const ModelFitCurve& c : st.curves) {
      if (only != nullptr && &c != only) continue;
      const PredictionQuery q = query_of(st, c.v0_m_s);
      double sum = 0.0, norm = 0.0;
      for (std::size_t i = 0; i < c.depth_m.size(); ++i) {
        if (c.depth_m[i] <= model.constants.peak_depth_m.value || !std::isfinite(c.force_smoothed_N[i])) continue;
        sum += std::pow(predicted_force(model, q, c.depth_m[i]) - c.force_smoothed_N[i], 2);
        norm += c.force_smoothed_N[i] * c.force_smoothed_N[i];
      }
      if (norm > 0.0) total += sum / norm;
    }
  }
  return total;
}

// The decay lengths tried: 0.1 to 20 grain diameters, 5 % apart.
std::vector<double> decay_grid(double grain_diameter_m) {
  std::vector<double> grid;
  for (double l = 0.1 * grain_diameter_m; l <= 20.0 * grain_diameter_m; l *= 1.05) grid.push_back(l);
  return grid;
}

// l and m together: for each l on the grid, m from the curves less that transient; the pair
// with the least misfit. l's uncertainty: the scatter of each curve's own best l at that m.
void fit_collapse_and_decay(std::span<const ModelFitStudy> studies, IntrusionModel& model) {
  ModelConstants& c = model.constants;
  double best = INFINITY;
  Estimate best_m{0.0, kNaN};
  double best_l = 2.0 * model.grains.diameter_m;
  const std::vector<double> grid = decay_grid(model.grains.diameter_m);
  for (double l : grid) {
    c.decay_length_m = {l, kNaN};
    c.collapse_exponent = fit_collapse_exponent(studies, model);
    const double r = misfit(studies, model);
    if (r < best) best = r, best_m = c.collapse_exponent, best_l = l;
  }
  c.collapse_exponent = best_m;
  std::vector<double> per_curve;
  for (const ModelFitStudy& st : studies) {
    for (const ModelFitCurve& curve : st.curves) {
      double curve_best = INFINITY, curve_l = best_l;
      for (double l : grid) {
        c.decay_length_m = {l, kNaN};
        const double r = misfit(studies, model, &curve);
        if (r < curve_best) curve_best = r, curve_l = l;
      }
      per_curve.push_back(curve_l);
    }
  }
  c.decay_length_m = {best_l, per_curve.size() > 1 ? mean_and_error(per_curve).uncertainty : kNaN};
}

ModelRange fitted_range(std::span<const ModelFitStudy> studies) {
  ModelRange r{INFINITY, -INFINITY, INFINITY, -INFINITY, INFINITY, -INFINITY, 0.0};
  for (const ModelFitStudy& st : studies) {
    for (const ModelFitSpeed& sp : st.speeds) {
      r.speed_min_m_s = std::min(r.speed_min_m_s, sp.v0_m_s);
      r.speed_max_m_s = std::max(r.speed_max_m_s, sp.v0_m_s);
    }
    r.diameter_min_m = std::min(r.diameter_min_m, st.diameter_m);
    r.diameter_max_m = std::max(r.diameter_max_m, st.diameter_m);
    r.gravity_min_m_s2 = std::min(r.gravity_min_m_s2, st.gravity_m_s2);
    r.gravity_max_m_s2 = std::max(r.gravity_max_m_s2, st.gravity_m_s2);
    for (const ModelFitCurve& c : st.curves) {
      if (!c.depth_m.empty()) r.max_depth_m = std::max(r.max_depth_m, c.depth_m.back());
    }
  }
  return r;
}

}  // namespace

IntrusionModel fit_intrusion_model(std::span<const ModelFitStudy> studies) {
  if (studies.empty()) throw InputError("STUDY_DIR", "(none)", "give at least one study folder");
  IntrusionModel model;
  model.grains = studies.front().grains;
  std::vector<Estimate> alphas, crossovers, peak_depths;
  std::vector<double> depths;
  for (const ModelFitStudy& st : studies) {
    if (!same_grains(st.grains, model.grains)) {
      throw InputError("STUDY_DIR", "(grains differ)", "every study must use the same grains (friction, density, diameter)");
    }
    alphas.push_back(st.alpha);
    for (const ModelFitSpeed& sp : st.speeds) {
      if (sp.crossover_t_tilde) crossovers.push_back(*sp.crossover_t_tilde);
      // The model's depth starts at the mean surface and its force rises linearly to the peak
      // at z_p > 0. A fast rod's peak comes in its first contact with the grains that stand
      // above the mean surface (roth2021: -0.1 to -0.4 mm at 1-3 m/s); such a peak is put just
      // below the surface, a twentieth of a grain deep, since the model has no force above it.
      depths.push_back(std::max(sp.peak_depth_m, kShallowestPeakDepthPerGrain * model.grains.diameter_m));
    }
  }
  ModelConstants& c = model.constants;
  c.alpha = weighted_mean(alphas);
  if (!std::isfinite(c.alpha.value)) throw InputError("STUDY_DIR", "(no alpha)", "the studies' analyses must hold alpha with its uncertainty");
  c.crossover_t_tilde = weighted_mean(crossovers);
  if (!std::isfinite(c.crossover_t_tilde.value)) {
    throw InputError("STUDY_DIR", "(no crossover)", "at least one speed's F/F_z must level off (a crossover t~ in its analysis)");
  }
  fit_peak_law(studies, c);
  c.peak_depth_m = mean_and_error(depths);
  fit_collapse_and_decay(studies, model);
  model.range = fitted_range(studies);
  return model;
}

}  // namespace intrude
