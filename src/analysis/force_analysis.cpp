#include "analysis/force_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace intrude {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double row_spacing(const std::vector<double>& depth) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < depth.size(); ++i) steps.push_back(depth[i] - depth[i - 1]);
  if (steps.empty()) return 0.0;
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  return steps[steps.size() / 2];
}

std::size_t half_window(double window_m, double spacing_m) {
  return spacing_m > 0.0 ? static_cast<std::size_t>(std::llround(0.5 * window_m / spacing_m)) : 0;
}

// Noise of one row, from the rows minus their smoothing over `window` rows, and the rows'
// correlation time.
void row_noise(const std::vector<double>& force, std::size_t half, double& sigma, double& tau) {
  const std::vector<double> smooth = moving_average(force, half);
  std::vector<double> r(force.size());
  double ss = 0.0;
  for (std::size_t i = 0; i < force.size(); ++i) {
    r[i] = force[i] - smooth[i];
    ss += r[i] * r[i];
  }
  sigma = force.size() > 1 ? std::sqrt(ss / static_cast<double>(force.size() - 1)) : 0.0;
  tau = correlation_time(r);
}

void find_peak(const ForceTrace& trace, const ForceAnalysisSettings& s, double spacing, SpeedAnalysis& out) {
  const std::size_t light_half = half_window(s.peak_smoothing_depth_m, spacing);
  const std::vector<double> light = moving_average(trace.force_N, light_half);
  std::size_t best = 0;
  bool found = false;
  for (std::size_t i = 0; i < light.size(); ++i) {
    if (trace.depth_m[i] > s.peak_search_depth_m) break;
    if (!found || light[i] > light[best]) best = i;
    found = true;
  }
  if (!found) {
    out.peak_force_N = {kNaN, kNaN};
    out.peak_depth_m = kNaN;
    return;
  }
  // The lightly smoothed maximum, as uncertain as a mean of its window's rows: the row noise
  // over the number of independent rows in the window.
  double sigma = 0.0, tau = 1.0;
  row_noise(trace.force_N, half_window(s.smoothing_depth_m, spacing), sigma, tau);
  const double rows = static_cast<double>(2 * light_half + 1);
  out.peak_force_N = {light[best], sigma * std::sqrt(std::min(1.0, tau / rows))};
  out.peak_depth_m = trace.depth_m[best];
}

void fit_alpha(const ForceTrace& trace, const ForceAnalysisSettings& s, SpeedAnalysis& out) {
  std::vector<double> z, f;
  const double exclusion = std::isfinite(out.peak_depth_m) ? out.peak_depth_m + s.peak_exclusion_m : 0.0;
  for (std::size_t i = 0; i < trace.depth_m.size(); ++i) {
    if (out.t_tilde[i] >= s.alpha_min_t_tilde && trace.depth_m[i] > exclusion) {
      z.push_back(trace.depth_m[i]);
      f.push_back(trace.force_N[i]);
    }
  }
  if (z.size() < 8 || z.back() - z.front() < s.alpha_min_window_m) return;
  const Estimate k = fit_through_origin(z, f);
  if (!std::isfinite(k.value)) return;
  out.alpha = Estimate{k.value / s.fz_scale(), k.uncertainty / s.fz_scale()};
  out.alpha_window_m = std::make_pair(z.front(), z.back());
}

void ratio_to_quasi_static(const ForceTrace& trace, const ForceAnalysisSettings& s, double alpha,
                           double alpha_relative_uncertainty, SpeedAnalysis& out) {
  const std::size_t n = trace.depth_m.size();
  const double exclusion = std::isfinite(out.peak_depth_m) ? out.peak_depth_m + s.peak_exclusion_m : 0.0;
  out.f_over_fz.assign(n, kNaN);
  out.peak_excluded.assign(n, false);
  std::vector<double> t, raw_ratio, weight;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = trace.depth_m[i];
    out.peak_excluded[i] = z <= exclusion;
    if (out.peak_excluded[i] || !(z > 0.0) || !std::isfinite(alpha)) continue;
    const double fz = alpha * s.fz_scale() * z;
    out.f_over_fz[i] = out.force_smoothed_N[i] / fz;
    t.push_back(out.t_tilde[i]);
    raw_ratio.push_back(trace.force_N[i] / fz);
    weight.push_back(fz * fz);  // the force's noise does not grow with depth; the ratio's falls
  }
  out.crossover = fit_hinge(t, raw_ratio, weight);
  if (!out.crossover) return;
  // F_z itself is uncertain through alpha: a level off by d(alpha)/alpha moves the point
  // where a decline of slope s meets it by that over s.
  if (out.crossover->slope > 0.0 && std::isfinite(alpha_relative_uncertainty)) {
    const double shift = alpha_relative_uncertainty / out.crossover->slope;
    out.crossover->crossover.uncertainty = std::hypot(out.crossover->crossover.uncertainty, shift);
  }
  // Noise of the smoothed ratio once levelled off; the first row within it after the peak.
  double ss = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(out.f_over_fz[i]) && out.t_tilde[i] >= out.crossover->crossover.value) {
      ss += (out.f_over_fz[i] - 1.0) * (out.f_over_fz[i] - 1.0);
      ++count;
    }
  }
  if (count == 0) return;
  const double noise = std::sqrt(ss / static_cast<double>(count));
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(out.f_over_fz[i]) && out.f_over_fz[i] <= 1.0 + noise) {
      out.first_reach_t_tilde = out.t_tilde[i];
      break;
    }
  }
}

}  // namespace

double ForceAnalysisSettings::t_tilde(double depth_m, double v0_m_s) const {
  return depth_m / v0_m_s * std::sqrt(gravity_m_s2 / rod_diameter_m);
}

ForceAnalysis analyze_forces(std::span<const ForceTrace> traces, const ForceAnalysisSettings& s) {
  ForceAnalysis result;
  std::vector<Estimate> alphas, crossovers;
  for (const ForceTrace& trace : traces) {
    SpeedAnalysis a;
    a.v0_m_s = trace.v0_m_s;
    const double spacing = row_spacing(trace.depth_m);
    a.force_smoothed_N = moving_average(trace.force_N, half_window(s.smoothing_depth_m, spacing));
    for (double z : trace.depth_m) a.t_tilde.push_back(s.t_tilde(z, trace.v0_m_s));
    find_peak(trace, s, spacing, a);
    fit_alpha(trace, s, a);
    if (a.alpha) alphas.push_back(*a.alpha);
    result.speeds.push_back(std::move(a));
  }
  if (!alphas.empty()) result.alpha = weighted_mean(alphas);
  const double alpha = result.alpha ? result.alpha->value : kNaN;
  const double alpha_rel = result.alpha ? result.alpha->uncertainty / result.alpha->value : kNaN;
  for (std::size_t k = 0; k < traces.size(); ++k) {
    ratio_to_quasi_static(traces[k], s, alpha, alpha_rel, result.speeds[k]);
    if (result.speeds[k].crossover) crossovers.push_back(result.speeds[k].crossover->crossover);
  }
  if (!crossovers.empty()) result.crossover_t_tilde = weighted_mean(crossovers);

  std::vector<double> v, peak, peak_unc;
  for (const SpeedAnalysis& a : result.speeds) {
    if (a.v0_m_s >= s.peak_fit_min_speed_m_s && std::isfinite(a.peak_force_N.value)) {
      v.push_back(a.v0_m_s);
      peak.push_back(a.peak_force_N.value);
      peak_unc.push_back(a.peak_force_N.uncertainty);
    }
  }
  result.peak_law = fit_power_law(v, peak, peak_unc);
  if (result.peak_law && result.alpha && result.peak_law->exponent > 0.0) {
    // A v_c^n = alpha mu rho g D^2 d: log v_c = (log(alpha S d) - log A) / n.
    const PowerLawFit& p = *result.peak_law;
    const double log_fz = std::log(result.alpha->value * s.fz_scale() * s.grain_diameter_m);
    const double log_vc = (log_fz - p.log_prefactor) / p.exponent;
    const double d_log_a = -1.0 / p.exponent, d_n = -log_vc / p.exponent, d_alpha = 1.0 / p.exponent;
    const double rel_alpha = result.alpha->uncertainty / result.alpha->value;
    const double var = d_log_a * d_log_a * p.var_log_prefactor + d_n * d_n * p.var_exponent + 2.0 * d_log_a * d_n * p.cov +
                       d_alpha * d_alpha * rel_alpha * rel_alpha;
    const double vc = std::exp(log_vc);
    result.v_c_m_s = Estimate{vc, vc * std::sqrt(std::max(0.0, var))};
  }
  return result;
}

double smoothed_force_at(const ForceTrace& trace, const SpeedAnalysis& speed, double depth_m) {
  const auto& z = trace.depth_m;
  if (z.empty() || depth_m < z.front() || depth_m > z.back()) return kNaN;
  const auto it = std::lower_bound(z.begin(), z.end(), depth_m);
  const std::size_t hi = static_cast<std::size_t>(it - z.begin());
  if (hi == 0) return speed.force_smoothed_N[0];
  const std::size_t lo = hi - 1;
  const double u = (depth_m - z[lo]) / (z[hi] - z[lo]);
  return (1.0 - u) * speed.force_smoothed_N[lo] + u * speed.force_smoothed_N[hi];
}

}  // namespace intrude
