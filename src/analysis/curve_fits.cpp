#include "analysis/curve_fits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace intrude {

std::vector<double> moving_average(std::span<const double> y, std::size_t half_window) {
  const std::size_t n = y.size();
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + y[i];
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half_window ? i - half_window : 0, hi = std::min(n, i + half_window + 1);
    out[i] = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
  }
  return out;
}

double correlation_time(std::span<const double> r) {
  const std::size_t n = r.size();
  if (n < 4) return 1.0;
  double mean = 0.0;
  for (double v : r) mean += v;
  mean /= static_cast<double>(n);
  double c0 = 0.0;
  for (double v : r) c0 += (v - mean) * (v - mean);
  if (c0 <= 0.0) return 1.0;
  double tau = 1.0;
  for (std::size_t lag = 1; lag < n / 2; ++lag) {
    double c = 0.0;
    for (std::size_t i = 0; i + lag < n; ++i) c += (r[i] - mean) * (r[i + lag] - mean);
    const double rho = c / c0;
    if (rho <= 0.0) break;
    tau += 2.0 * rho;
  }
  return tau;
}

Estimate fit_through_origin(std::span<const double> x, std::span<const double> y) {
  const std::size_t n = std::min(x.size(), y.size());
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  if (n < 2 || sxx <= 0.0) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  const double k = sxy / sxx;
  std::vector<double> residuals(n);
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    residuals[i] = y[i] - k * x[i];
    ss += residuals[i] * residuals[i];
  }
  const double variance = ss / static_cast<double>(n - 1);
  return {k, std::sqrt(variance * correlation_time(residuals) / sxx)};
}

LineFit fit_line(std::span<const double> x, std::span<const double> y) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 3) return {{nan, nan}, {nan, nan}};
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (sxx <= 0.0) return {{nan, nan}, {nan, nan}};
  const double b = sxy / sxx, a = my - b * mx;
  std::vector<double> residuals(n);
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    residuals[i] = y[i] - a - b * x[i];
    ss += residuals[i] * residuals[i];
  }
  const double variance = ss / static_cast<double>(n - 2) * correlation_time(residuals);
  const double var_b = variance / sxx;
  const double var_a = variance * (1.0 / static_cast<double>(n) + mx * mx / sxx);
  return {{a, std::sqrt(var_a)}, {b, std::sqrt(var_b)}};
}

Estimate mean_and_error(std::span<const double> values) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (values.empty()) return {nan, nan};
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  if (values.size() < 2) return {mean, nan};
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  const double n = static_cast<double>(values.size());
  return {mean, std::sqrt(ss / (n - 1.0) / n)};
}

double PowerLawFit::prefactor() const { return std::exp(log_prefactor); }

std::optional<PowerLawFit> fit_power_law(std::span<const double> x, std::span<const double> y, std::span<const double> dy) {
  std::vector<double> lx, ly, w;
  bool all_weighted = true;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0 && y[i] > 0.0)) continue;
    lx.push_back(std::log(x[i]));
    ly.push_back(std::log(y[i]));
    const double rel = i < dy.size() ? dy[i] / y[i] : 0.0;
    all_weighted = all_weighted && rel > 0.0 && std::isfinite(rel);
    w.push_back(rel);
  }
  const std::size_t n = lx.size();
  if (n < 2) return std::nullopt;
  for (double& wi : w) wi = all_weighted ? 1.0 / (wi * wi) : 1.0;
  double sw = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sw += w[i];
    sx += w[i] * lx[i];
    sy += w[i] * ly[i];
    sxx += w[i] * lx[i] * lx[i];
    sxy += w[i] * lx[i] * ly[i];
  }
  const double det = sw * sxx - sx * sx;
  if (!(det > 0.0)) return std::nullopt;
  PowerLawFit f;
  f.exponent = (sw * sxy - sx * sy) / det;
  f.log_prefactor = (sy - f.exponent * sx) / sw;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = ly[i] - f.log_prefactor - f.exponent * lx[i];
    chi2 += w[i] * r * r;
  }
  // Without stated uncertainties the scatter sets them; with them, excess scatter inflates them.
  double scale = 1.0;
  if (n > 2) {
    const double reduced = chi2 / static_cast<double>(n - 2);
    scale = all_weighted ? std::max(1.0, reduced) : reduced;
  } else if (!all_weighted) {
    scale = std::numeric_limits<double>::quiet_NaN();
  }
  f.var_exponent = scale * sw / det;
  f.var_log_prefactor = scale * sxx / det;
  f.cov = -scale * sx / det;
  return f;
}

namespace {

struct HingeMinimum {
  double crossover, slope;
};

// Weighted chi^2 of the best slope at crossover tc.
double hinge_chi2(std::span<const double> t, std::span<const double> y, std::span<const double> w, double tc, double& slope) {
  double suu = 0.0, suy = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double u = std::max(0.0, tc - t[i]);
    suu += w[i] * u * u;
    suy += w[i] * u * (y[i] - 1.0);
  }
  slope = suu > 0.0 ? std::max(0.0, suy / suu) : 0.0;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = y[i] - 1.0 - slope * std::max(0.0, tc - t[i]);
    chi2 += w[i] * r * r;
  }
  return chi2;
}

// The least-squares hinge: a grid of 200 crossovers spanning the data, refined 100-fold
// around the best; nothing when the best lies in the last 5% (the curve has not levelled off).
std::optional<HingeMinimum> best_hinge(std::span<const double> t, std::span<const double> y, std::span<const double> w,
                                       double t_lo, double t_hi) {
  constexpr std::size_t kCoarse = 200, kFine = 100;
  const double step = (t_hi - t_lo) / static_cast<double>(kCoarse);
  double best_chi2 = std::numeric_limits<double>::infinity(), slope = 0.0;
  std::size_t best_k = 0;
  for (std::size_t k = 0; k <= kCoarse; ++k) {
    const double chi2 = hinge_chi2(t, y, w, t_lo + static_cast<double>(k) * step, slope);
    if (chi2 < best_chi2) {
      best_chi2 = chi2;
      best_k = k;
    }
  }
  if (best_k >= kCoarse - kCoarse / 20) return std::nullopt;
  HingeMinimum best{t_lo + static_cast<double>(best_k) * step, 0.0};
  const double lo = std::max(t_lo, best.crossover - step);
  for (std::size_t k = 0; k <= 2 * kFine; ++k) {
    const double tc = lo + static_cast<double>(k) * step / static_cast<double>(kFine);
    const double chi2 = hinge_chi2(t, y, w, tc, slope);
    if (chi2 <= best_chi2) {
      best_chi2 = chi2;
      best.crossover = tc;
    }
  }
  hinge_chi2(t, y, w, best.crossover, best.slope);
  return best;
}

}  // namespace

std::optional<HingeFit> fit_hinge(std::span<const double> t_in, std::span<const double> y_in, std::span<const double> weights) {
  const std::size_t n = std::min(t_in.size(), y_in.size());
  if (n < 8) return std::nullopt;
  const std::span<const double> t = t_in.first(n), y = y_in.first(n);
  std::vector<double> w(n, 1.0);
  for (std::size_t i = 0; i < n && i < weights.size(); ++i) w[i] = weights[i];
  const auto [t_lo_it, t_hi_it] = std::minmax_element(t.begin(), t.end());
  const double t_lo = *t_lo_it, t_hi = *t_hi_it;
  if (!(t_hi > t_lo)) return std::nullopt;
  const std::optional<HingeMinimum> best = best_hinge(t, y, w, t_lo, t_hi);
  if (!best) return std::nullopt;
  HingeFit fit;
  fit.crossover.value = best->crossover;
  fit.slope = best->slope;
  // Residuals scaled to unit weight, in the order of the rows.
  std::vector<double> model(n), scaled(n);
  double chi2 = 0.0, sum_w = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    model[i] = 1.0 + fit.slope * std::max(0.0, fit.crossover.value - t[i]);
    scaled[i] = std::sqrt(w[i]) * (y[i] - model[i]);
    chi2 += scaled[i] * scaled[i];
    sum_w += w[i];
  }
  fit.residual_rms = std::sqrt(chi2 / sum_w);
  // Moving-block bootstrap of the residuals (blocks of three correlation times) keeps their
  // correlation; the spread of the refitted crossovers is its uncertainty.
  const auto block = static_cast<std::size_t>(std::max(1.0, std::round(3.0 * correlation_time(scaled))));
  std::uint64_t state = 0x9e3779b97f4a7c15ull ^ n;
  auto next = [&state]() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  std::vector<double> resampled(n), estimates;
  for (int b = 0; b < 64; ++b) {
    for (std::size_t i = 0; i < n;) {
      const std::size_t start = n > block ? next() % (n - block + 1) : 0;
      for (std::size_t k = 0; k < block && i < n; ++k, ++i) resampled[i] = model[i] + scaled[start + k < n ? start + k : n - 1] / std::sqrt(w[i]);
    }
    if (const auto refit = best_hinge(t, resampled, w, t_lo, t_hi)) estimates.push_back(refit->crossover);
  }
  // Resamples that never level off count as far away: an open-ended uncertainty.
  if (estimates.size() < 48) {
    fit.crossover.uncertainty = std::numeric_limits<double>::infinity();
    return fit;
  }
  double mean = 0.0, ss = 0.0;
  for (double e : estimates) mean += e;
  mean /= static_cast<double>(estimates.size());
  for (double e : estimates) ss += (e - mean) * (e - mean);
  fit.crossover.uncertainty = std::sqrt(ss / static_cast<double>(estimates.size() - 1));
  return fit;
}

Estimate weighted_mean(std::span<const Estimate> values) {
  double sw = 0.0, swx = 0.0;
  std::size_t n = 0;
  for (const Estimate& e : values) {
    if (!(std::isfinite(e.value) && e.uncertainty > 0.0 && std::isfinite(e.uncertainty))) continue;
    const double w = 1.0 / (e.uncertainty * e.uncertainty);
    sw += w;
    swx += w * e.value;
    ++n;
  }
  if (n == 0) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  const double mean = swx / sw;
  double chi2 = 0.0;
  for (const Estimate& e : values) {
    if (!(std::isfinite(e.value) && e.uncertainty > 0.0 && std::isfinite(e.uncertainty))) continue;
    chi2 += (e.value - mean) * (e.value - mean) / (e.uncertainty * e.uncertainty);
  }
  const double scale = n > 1 ? std::max(1.0, chi2 / static_cast<double>(n - 1)) : 1.0;
  return {mean, std::sqrt(scale / sw)};
}

}  // namespace intrude
