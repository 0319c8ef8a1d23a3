#include "analysis/flow_findings.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

namespace {

// Rows are 0.5 mm of travel apart and noisy; the momentum is read off a 5-row moving average.
constexpr std::size_t kSmoothHalfRows = 2;

}  // namespace

FlowFindings flow_findings(const FlowSeries& s, double phi0) {
  FlowFindings f;
  f.v0_m_s = s.v0_m_s;
  const std::size_t n = s.t_tilde.size();
  if (n == 0) return f;
  f.max_t_tilde = s.t_tilde.back();
  for (std::size_t i = 0; i < n; ++i) {
    if (!(s.t_tilde[i] < 1.0) || !std::isfinite(s.annulus_phi[i])) continue;
    const double dilation = phi0 - s.annulus_phi[i];
    if (!f.max_dilation || dilation > *f.max_dilation) {
      f.max_dilation = dilation;
      f.max_dilation_t_tilde = s.t_tilde[i];
    }
  }
  const std::vector<double> fast = moving_average(s.fast_momentum, kSmoothHalfRows);
  std::size_t best = 1;
  for (std::size_t i = 1; i < n; ++i) {
    if (fast[i] > fast[best]) best = i;
  }
  if (n > 2 && fast[best] > 0.0) f.fast_momentum_peak_t_tilde = s.t_tilde[best];
  std::vector<double> lt, lp;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.t_tilde[i] >= 1.0 && s.mean_moving_momentum[i] > 0.0) {
      lt.push_back(std::log(s.t_tilde[i]));
      lp.push_back(std::log(s.mean_moving_momentum[i]));
    }
  }
  if (lt.size() >= 8 && lt.back() - lt.front() > 0.2) f.mean_momentum_exponent = fit_line(lt, lp).slope;
  return f;
}

std::optional<double> sign_change_t_tilde(std::span<const double> t, std::span<const double> v) {
  for (std::size_t i = 1; i < std::min(t.size(), v.size()); ++i) {
    if (v[i - 1] > 0.0 && !(v[i] > 0.0) && std::isfinite(v[i])) {
      return t[i - 1] + (t[i] - t[i - 1]) * v[i - 1] / (v[i - 1] - v[i]);
    }
  }
  return std::nullopt;
}

}  // namespace intrude
