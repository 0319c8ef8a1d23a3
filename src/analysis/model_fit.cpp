#include "analysis/model_fit.hpp"


#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace intrude {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool same_grains(const ModelGrains& a, const ModelGrains& b) {
  auto close = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(std::abs(x), std::abs(y)); };
  return close(a.friction, b.friction) && close(a.density_kg_m3, b.density_kg_m3) && close(a.diameter_m, b.diameter_m);
}

// s of F / F_z = 1 + s (t~_c - t~): through the origin over each curve's rows before t~_c,
// less the current model's impact transient (none on the first pass).
Estimate fit_decline_slope(std::span<const ModelFitStudy> studies, const IntrusionModel* current, bool first_pass) {
  const double crossover = current->constants.crossover_t_tilde.value;
  std::vector<Estimate> per_curve;
  for (const ModelFitStudy& st : studies) {
    const double fz_scale = current->constants.alpha.value * st.grains.friction * st.grains.density_kg_m3 * st.gravity_m_s2 *
                            st.diameter_m * st.diameter_m;
    for (const ModelFitCurve& c : st.curves) {
      PredictionQuery q;
      q.speed_m_s = c.v0_m_s, q.diameter_m = st.diameter_m, q.gravity_m_s2 = st.gravity_m_s2;
      std::vector<double> x, y;
      for (std::size_t i = 0; i < c.t_tilde.size(); ++i) {
        if (!std::isfinite(c.f_over_fz[i]) || !(c.t_tilde[i] > 0.0) || c.t_tilde[i] >= crossover) continue;
        const double transient = first_pass ? 0.0 : impact_transient(*current, q, c.depth_m[i]) / (fz_scale * c.depth_m[i]);
        x.push_back(crossover - c.t_tilde[i]);
        y.push_back(c.f_over_fz[i] - 1.0 - transient);
      }
      if (x.size() >= 8) per_curve.push_back(fit_through_origin(x, y));
    }
  }
  const Estimate s = weighted_mean(per_curve);
  return std::isfinite(s.value) ? s : Estimate{0.0, kNaN};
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

// l = (integral of the force above the collapse curve below z_p) / (its excess at z_p), per
// inertial speed; ends where the excess first falls to zero or 20 grain diameters below z_p.
Estimate fit_decay_length(std::span<const ModelFitStudy> studies, const ModelConstants& c) {
  std::vector<double> lengths;
  for (const ModelFitStudy& st : studies) {
    const double fz_scale = c.alpha.value * st.grains.friction * st.grains.density_kg_m3 * st.gravity_m_s2 * st.diameter_m * st.diameter_m;
    for (const ModelFitSpeed& sp : st.speeds) {
      if (sp.v0_m_s < st.peak_fit_min_speed_m_s) continue;
      const auto curve = std::find_if(st.curves.begin(), st.curves.end(), [&](const ModelFitCurve& k) { return k.v0_m_s == sp.v0_m_s; });
      if (curve == st.curves.end()) continue;
      const double z_scale = sp.v0_m_s * std::sqrt(st.diameter_m / st.gravity_m_s2);
      auto excess_at = [&](std::size_t i) {
        const double z = curve->depth_m[i];
        const double base = fz_scale * z * (1.0 + c.decline_slope.value * std::max(0.0, c.crossover_t_tilde.value - z / z_scale));
        return curve->force_smoothed_N[i] - base;
      };
      const double zp = sp.peak_depth_m;
      const double base_p = fz_scale * zp * (1.0 + c.decline_slope.value * std::max(0.0, c.crossover_t_tilde.value - zp / z_scale));
      const double excess_p = sp.peak_force_N.value - base_p;
      if (!(excess_p > 0.0)) continue;
      double area = 0.0;
      for (std::size_t i = 1; i < curve->depth_m.size(); ++i) {
        if (curve->depth_m[i - 1] < zp) continue;
        if (curve->depth_m[i] > zp + 20.0 * st.grains.diameter_m) break;
        const double e0 = excess_at(i - 1), e1 = excess_at(i);
        if (e1 <= 0.0) break;
        area += 0.5 * (e0 + e1) * (curve->depth_m[i] - curve->depth_m[i - 1]);
      }
      if (area > 0.0) lengths.push_back(area / excess_p);
    }
  }
  if (lengths.empty()) return {2.0 * studies.front().grains.diameter_m, kNaN};
  return mean_and_error(lengths);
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
      depths.push_back(sp.peak_depth_m);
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
  // s and l depend on each other (the transient's tail lies under the collapse curve): a few
  // alternations settle them.
  for (int pass = 0; pass < 4; ++pass) {
    c.decline_slope = fit_decline_slope(studies, &model, pass == 0);
    c.decay_length_m = fit_decay_length(studies, c);
  }
  model.range = fitted_range(studies);
  return model;
}

}  // namespace intrude
