#include "analysis/penetration_fit.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

std::optional<KatsuragiDurianFit> fit_katsuragi_durian(const PenetrationTrace& t, double mass_kg, double until_time_s) {
  // Normal equations of F = k z + b (m v^2), b = 1/d1.
  double szz = 0.0, szq = 0.0, sqq = 0.0, szf = 0.0, sqf = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < t.depth_m.size(); ++i) {
    if (t.depth_m[i] <= 0.0 || t.time_s[i] > until_time_s) continue;
    const double z = t.depth_m[i], q = mass_kg * t.speed_m_s[i] * t.speed_m_s[i], f = t.force_z_N[i];
    szz += z * z; szq += z * q; sqq += q * q; szf += z * f; sqf += q * f;
    ++n;
  }
  const double det = szz * sqq - szq * szq;
  if (n < 3 || !(det > 0.0)) return std::nullopt;
  const double k = (szf * sqq - sqf * szq) / det, b = (sqf * szz - szf * szq) / det;
  if (!(b > 0.0)) return std::nullopt;
  double ss = 0.0;
  for (std::size_t i = 0; i < t.depth_m.size(); ++i) {
    if (t.depth_m[i] <= 0.0 || t.time_s[i] > until_time_s) continue;
    const double r = t.force_z_N[i] - k * t.depth_m[i] - b * mass_kg * t.speed_m_s[i] * t.speed_m_s[i];
    ss += r * r;
  }
  const double s2 = n > 2 ? ss / (n - 2) : 0.0;
  KatsuragiDurianFit fit;
  fit.k_N_m = k;
  fit.k_uncertainty_N_m = std::sqrt(s2 * sqq / det);
  fit.d1_m = 1.0 / b;
  fit.d1_uncertainty_m = std::sqrt(s2 * szz / det) / (b * b);  // d(1/b) = db / b^2
  fit.rms_residual_N = std::sqrt(ss / n);
  fit.rows = n;
  return fit;
}

PenetrationOutcome integrate_katsuragi_durian(double m, double g, double applied_N, double k, double d1, double z0, double v0,
                                              double max_time_s, std::vector<PenetrationPoint>* path, double path_interval_s) {
  auto acceleration = [&](double z, double v) {
    const double grains = z > 0.0 ? k * z + m * v * std::fabs(v) / d1 : 0.0;  // the drag opposes the motion
    return g + (applied_N - grains) / m;
  };
  // Classical Runge-Kutta with a step far below the law's own times (sqrt(m/k) and d1/v0).
  const double scale = std::min(std::sqrt(m / std::max(k, 1e-300)), v0 > 0.0 ? d1 / v0 : INFINITY);
  const double h = std::clamp(scale / 2000.0, 1e-9, 1e-5);
  double z = z0, v = v0, t = 0.0, peak = v0, next_point = 0.0;
  while (t < max_time_s) {
    if (path && t >= next_point) {
      path->push_back({t, z, v});
      next_point += path_interval_s;
    }
    const double k1z = v, k1v = acceleration(z, v);
    const double k2z = v + 0.5 * h * k1v, k2v = acceleration(z + 0.5 * h * k1z, v + 0.5 * h * k1v);
    const double k3z = v + 0.5 * h * k2v, k3v = acceleration(z + 0.5 * h * k2z, v + 0.5 * h * k2v);
    const double k4z = v + h * k3v, k4v = acceleration(z + h * k3z, v + h * k3v);
    const double z_before = z, v_before = v;
    z += h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    t += h;
    peak = std::max(peak, v);
    const double reference = v0 > 0.0 ? v0 : peak;
    const double threshold = 0.01 * reference;
    if (reference > 0.0 && v < threshold) {
      // The crossing, linearly between the two steps.
      const double f = v_before > v ? std::clamp((v_before - threshold) / (v_before - v), 0.0, 1.0) : 1.0;
      const PenetrationOutcome o{z_before + f * (z - z_before), t - h + f * h, true};
      if (path) path->push_back({o.time_s, o.depth_m, threshold});
      return o;
    }
  }
  return {z, t, false};
}

double grain_work_J(const PenetrationTrace& t, double start_depth_m, double until_time_s) {
  double work = 0.0, previous = start_depth_m;
  for (std::size_t i = 0; i < t.depth_m.size() && t.time_s[i] <= until_time_s; ++i) {
    work += t.force_z_N[i] * (t.depth_m[i] - previous);
    previous = t.depth_m[i];
  }
  return work;
}

std::optional<LogSlope> log_log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (x[i] > 0.0 && y[i] > 0.0) {
      lx.push_back(std::log(x[i]));
      ly.push_back(std::log(y[i]));
    }
  }
  const std::size_t n = lx.size();
  if (n < 2) return std::nullopt;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) { mx += lx[i]; my += ly[i]; }
  mx /= static_cast<double>(n); my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) { sxx += (lx[i] - mx) * (lx[i] - mx); sxy += (lx[i] - mx) * (ly[i] - my); }
  if (!(sxx > 0.0)) return std::nullopt;
  const double slope = sxy / sxx, intercept = my - slope * mx;
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += std::pow(ly[i] - intercept - slope * lx[i], 2);
  const double se = n > 2 ? std::sqrt(ss / static_cast<double>(n - 2) / sxx) : 0.0;
  return LogSlope{slope, se, std::exp(intercept)};
}

}  // namespace intrude
