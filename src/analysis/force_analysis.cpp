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

// The lightly smoothed maximum above peak_search_depth; its uncertainty is the row noise over
// the number of independent rows in the light window (one realization).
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
  double sigma = 0.0, tau = 1.0;
  row_noise(trace.force_N, half_window(s.smoothing_depth_m, spacing), sigma, tau);
  const double rows = static_cast<double>(2 * light_half + 1);
  out.peak_force_N = {light[best], sigma * std::sqrt(std::min(1.0, tau / rows))};
  out.peak_depth_m = trace.depth_m[best];
}

double interpolate(const std::vector<double>& z, const std::vector<double>& y, double at) {
  if (z.empty() || !(at >= z.front() && at <= z.back())) return kNaN;
  const auto it = std::lower_bound(z.begin(), z.end(), at);
  const std::size_t hi = static_cast<std::size_t>(it - z.begin());
  if (hi == 0) return y[0];
  const std::size_t lo = hi - 1;
  const double u = (at - z[lo]) / (z[hi] - z[lo]);
  return (1.0 - u) * y[lo] + u * y[hi];
}

// The realizations' mean on the deepest one's depths: at each depth, the mean of those that
// reach it. A study may run one realization deeper than the others (intruder.realization_depth:
// the peak needs only the first centimetres, the crossover of a fast speed the deep run), so
// below the depth they all reach the mean is over fewer of them.
ForceTrace mean_trace(std::span<const ForceTrace* const> realizations) {
  const ForceTrace* deepest = realizations.front();
  for (const ForceTrace* r : realizations) {
    if (!r->depth_m.empty() && (deepest->depth_m.empty() || r->depth_m.back() > deepest->depth_m.back())) deepest = r;
  }
  const ForceTrace& base = *deepest;
  if (realizations.size() == 1) return base;
  ForceTrace mean;
  mean.v0_m_s = base.v0_m_s;
  for (std::size_t i = 0; i < base.depth_m.size(); ++i) {
    const double z = base.depth_m[i];
    double sum = 0.0;
    int covering = 0;
    for (const ForceTrace* r : realizations) {
      const double f = interpolate(r->depth_m, r->force_N, z);
      if (!std::isfinite(f)) continue;
      sum += f;
      ++covering;
    }
    if (covering == 0) continue;
    mean.depth_m.push_back(z);
    mean.time_s.push_back(base.time_s[i]);
    mean.force_N.push_back(sum / static_cast<double>(covering));
  }
  return mean;
}

// The deepest depth every realization reaches.
double common_depth(std::span<const ForceTrace* const> realizations) {
  double common = INFINITY;
  for (const ForceTrace* r : realizations) common = std::min(common, r->depth_m.empty() ? 0.0 : r->depth_m.back());
  return common;
}

// The study's alpha window on a speed's curve: from the end of its peak region to floor
// clearance above the floor, and no deeper than every realization reaches (the scatter
// between them is alpha's uncertainty, so each must cover the window).
std::pair<double, double> alpha_window(const SpeedAnalysis& speed, const ForceAnalysisSettings& s) {
  const double start = std::isfinite(speed.peak_depth_m) ? speed.peak_depth_m + s.peak_exclusion_m : s.peak_exclusion_m;
  return {start, std::min(s.bed_depth_m - s.floor_clearance_m, speed.common_depth_m)};
}

std::optional<AlphaFit> fit_alpha_window(const ForceTrace& trace, std::pair<double, double> window, const ForceAnalysisSettings& s) {
  std::vector<double> z, f;
  for (std::size_t i = 0; i < trace.depth_m.size(); ++i) {
    if (trace.depth_m[i] > window.first && trace.depth_m[i] <= window.second) {
      z.push_back(trace.depth_m[i]);
      f.push_back(trace.force_N[i]);
    }
  }
  if (z.size() < 8 || z.back() - z.front() < s.alpha_min_window_m) return std::nullopt;
  const Estimate k = fit_through_origin(z, f);
  if (!std::isfinite(k.value)) return std::nullopt;
  const LineFit line = fit_line(z, f);
  const double scale = s.fz_scale();
  return AlphaFit{{k.value / scale, k.uncertainty / scale},
                  {line.slope.value / scale, line.slope.uncertainty / scale},
                  line.intercept,
                  {z.front(), z.back()}};
}

// Diagnostic: a speed's own late part, t~ >= alpha_min_t_tilde.
std::optional<Estimate> fit_alpha_late(const SpeedAnalysis& speed, const ForceAnalysisSettings& s) {
  std::vector<double> z, f;
  const double exclusion = std::isfinite(speed.peak_depth_m) ? speed.peak_depth_m + s.peak_exclusion_m : 0.0;
  const ForceTrace& trace = speed.mean;
  for (std::size_t i = 0; i < trace.depth_m.size(); ++i) {
    if (speed.t_tilde[i] >= s.alpha_min_t_tilde && trace.depth_m[i] > exclusion &&
        trace.depth_m[i] <= s.bed_depth_m - s.floor_clearance_m) {
      z.push_back(trace.depth_m[i]);
      f.push_back(trace.force_N[i]);
    }
  }
  if (z.size() < 8 || z.back() - z.front() < s.alpha_min_window_m) return std::nullopt;
  const Estimate k = fit_through_origin(z, f);
  if (!std::isfinite(k.value)) return std::nullopt;
  return Estimate{k.value / s.fz_scale(), k.uncertainty / s.fz_scale()};
}

void ratio_to_quasi_static(const ForceAnalysisSettings& s, double alpha, double alpha_relative_uncertainty, SpeedAnalysis& out) {
  const ForceTrace& trace = out.mean;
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

// One speed from its realizations: the mean curve, its smoothing, and the peak with the
// realizations' scatter.
SpeedAnalysis analyze_speed(std::span<const ForceTrace* const> realizations, const ForceAnalysisSettings& s) {
  SpeedAnalysis a;
  a.v0_m_s = realizations.front()->v0_m_s;
  a.realizations = static_cast<int>(realizations.size());
  a.mean = mean_trace(realizations);
  a.common_depth_m = common_depth(realizations);
  const double spacing = row_spacing(a.mean.depth_m);
  a.force_smoothed_N = moving_average(a.mean.force_N, half_window(s.smoothing_depth_m, spacing));
  for (double z : a.mean.depth_m) a.t_tilde.push_back(s.t_tilde(z, a.v0_m_s));
  find_peak(a.mean, s, spacing, a);
  if (realizations.size() > 1 && std::isfinite(a.peak_depth_m)) {
    std::vector<double> at_peak;
    for (const ForceTrace* r : realizations) {
      const std::vector<double> light = moving_average(r->force_N, half_window(s.peak_smoothing_depth_m, row_spacing(r->depth_m)));
      at_peak.push_back(interpolate(r->depth_m, light, a.peak_depth_m));
    }
    a.peak_force_N.uncertainty = mean_and_error(at_peak).uncertainty;
  }
  return a;
}

}  // namespace

double ForceAnalysisSettings::t_tilde(double depth_m, double v0_m_s) const {
  return depth_m / v0_m_s * std::sqrt(gravity_m_s2 / rod_diameter_m);
}

ForceAnalysis analyze_forces(std::span<const ForceTrace> traces, const ForceAnalysisSettings& s,
                             std::span<const double> pending_speeds) {
  ForceAnalysis result;
  result.v_c_m_s = std::sqrt(2.0 * s.gravity_m_s2 * s.grain_diameter_m);
  result.pending_speeds.assign(pending_speeds.begin(), pending_speeds.end());
  std::sort(result.pending_speeds.begin(), result.pending_speeds.end());
  const auto pending = [&](double v0) {
    return std::find(result.pending_speeds.begin(), result.pending_speeds.end(), v0) != result.pending_speeds.end();
  };
  std::vector<double> speeds;
  for (const ForceTrace& t : traces) {
    if (!pending(t.v0_m_s) && std::find(speeds.begin(), speeds.end(), t.v0_m_s) == speeds.end()) speeds.push_back(t.v0_m_s);
  }
  std::sort(speeds.begin(), speeds.end());
  std::vector<std::vector<const ForceTrace*>> groups(speeds.size());
  for (const ForceTrace& t : traces) {
    if (pending(t.v0_m_s)) continue;
    groups[static_cast<std::size_t>(std::find(speeds.begin(), speeds.end(), t.v0_m_s) - speeds.begin())].push_back(&t);
  }
  for (const auto& group : groups) result.speeds.push_back(analyze_speed(group, s));
  // The crossover over the speeds uses every speed; alpha the slowest; the peak law those at
  // peak_fit_min_speed or faster, and alpha.
  result.crossover_pending = !result.pending_speeds.empty();
  result.alpha_pending = !result.pending_speeds.empty() && (speeds.empty() || result.pending_speeds.front() < speeds.front());
  result.peak_law_pending = result.alpha_pending || (!result.pending_speeds.empty() &&
                                                     result.pending_speeds.back() >= s.peak_fit_min_speed_m_s);
  if (result.alpha_pending) result.alpha_speed_m_s = result.pending_speeds.front();
  if (result.speeds.empty()) return result;

  // alpha from the slowest speed, where the crossover comes first (z* = v0 sqrt(D / g)).
  SpeedAnalysis& slowest = result.speeds.front();
  if (!result.alpha_pending) {
    result.alpha_speed_m_s = slowest.v0_m_s;
    slowest.alpha_fit = fit_alpha_window(slowest.mean, alpha_window(slowest, s), s);
  }
  if (slowest.alpha_fit) {
    const std::pair<double, double> window = alpha_window(slowest, s);
    for (const ForceTrace* r : groups.front()) {
      if (const auto fit = fit_alpha_window(*r, window, s)) slowest.realization_alpha.push_back(fit->alpha.value);
    }
    result.alpha = slowest.alpha_fit;
    if (slowest.realization_alpha.size() > 1) {
      result.alpha->alpha.uncertainty = mean_and_error(slowest.realization_alpha).uncertainty;
    }
  }
  const double alpha = result.alpha ? result.alpha->alpha.value : kNaN;
  const double alpha_rel = result.alpha ? result.alpha->alpha.uncertainty / result.alpha->alpha.value : kNaN;
  std::vector<Estimate> crossovers;
  for (SpeedAnalysis& a : result.speeds) {
    a.alpha_late = fit_alpha_late(a, s);
    ratio_to_quasi_static(s, alpha, alpha_rel, a);
    if (a.crossover) crossovers.push_back(a.crossover->crossover);
    a.peak_quasi_static_N = std::isfinite(alpha) && std::isfinite(a.peak_depth_m)
                                ? alpha * s.fz_scale() * std::max(0.0, a.peak_depth_m)
                                : 0.0;
  }
  if (!crossovers.empty() && !result.crossover_pending) result.crossover_t_tilde = weighted_mean(crossovers);

  std::vector<double> v, excess, excess_unc;
  for (const SpeedAnalysis& a : result.speeds) {
    const double y = a.peak_force_N.value - a.peak_quasi_static_N;
    if (a.v0_m_s >= s.peak_fit_min_speed_m_s && std::isfinite(y) && y > 0.0) {
      v.push_back(a.v0_m_s);
      excess.push_back(y);
      excess_unc.push_back(a.peak_force_N.uncertainty);
    }
  }
  if (!result.peak_law_pending) result.peak_law = fit_power_law(v, excess, excess_unc);
  return result;
}

double smoothed_force_at(const SpeedAnalysis& speed, double depth_m) {
  return interpolate(speed.mean.depth_m, speed.force_smoothed_N, depth_m);
}

}  // namespace intrude
