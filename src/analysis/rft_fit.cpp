#include "analysis/rft_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace intrude {

namespace {

// The angles in the range where the series holds, and whether alpha_x flips sign there.
struct Folded {
  double beta, gamma, x_sign;
};

Folded fold(double beta, double gamma) {
  beta = std::remainder(beta, M_PI);     // into [-pi/2, pi/2]
  gamma = std::remainder(gamma, 2.0 * M_PI);  // into [-pi, pi]
  if (gamma > 0.5 * M_PI) return {-beta, M_PI - gamma, -1.0};
  if (gamma < -0.5 * M_PI) return {-beta, -M_PI - gamma, -1.0};
  return {beta, gamma, 1.0};
}

std::array<double, 5> z_basis(double b, double g) {
  return {1.0, std::cos(2.0 * b), std::sin(2.0 * b + g), std::sin(g), std::sin(-2.0 * b + g)};
}
std::array<double, 4> x_basis(double b, double g) {
  return {std::cos(2.0 * b + g), std::cos(g), std::sin(-2.0 * b + g), std::sin(2.0 * b)};
}

// Least squares by the normal equations with partial pivoting; a pivot below `tiny` times
// the diagonal's largest marks an unconstrained coefficient (set to 0).
template <std::size_t N>
std::array<double, N> least_squares(const std::vector<std::array<double, N>>& rows, const std::vector<double>& rhs,
                                    std::array<bool, N>& free) {
  double a[N][N + 1] = {};
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t j = 0; j < N; ++j) a[i][j] += rows[r][i] * rows[r][j];
      a[i][N] += rows[r][i] * rhs[r];
    }
  }
  double scale = 0.0;
  for (std::size_t i = 0; i < N; ++i) scale = std::max(scale, a[i][i]);
  const double tiny = 1e-10 * scale;
  std::array<bool, N> used{};
  std::array<int, N> pivot_of{};
  pivot_of.fill(-1);
  // Gauss-Jordan, choosing the largest remaining diagonal (symmetric positive semi-definite).
  for (std::size_t step = 0; step < N; ++step) {
    int p = -1;
    for (std::size_t i = 0; i < N; ++i) {
      if (!used[i] && (p < 0 || a[i][i] > a[p][p])) p = static_cast<int>(i);
    }
    if (p < 0 || !(a[p][p] > tiny)) break;
    const auto k = static_cast<std::size_t>(p);
    used[k] = true;
    pivot_of[k] = p;
    for (std::size_t i = 0; i < N; ++i) {
      if (i == k) continue;
      const double f = a[i][k] / a[k][k];
      for (std::size_t j = 0; j <= N; ++j) a[i][j] -= f * a[k][j];
    }
  }
  std::array<double, N> x{};
  for (std::size_t i = 0; i < N; ++i) {
    free[i] = !used[i];
    x[i] = used[i] ? a[i][N] / a[i][i] : 0.0;
  }
  return x;
}

}  // namespace

RftAlpha rft_alpha(const RftCoefficients& c, double beta_rad, double gamma_rad) {
  const Folded f = fold(beta_rad, gamma_rad);
  const auto zb = z_basis(f.beta, f.gamma);
  const auto xb = x_basis(f.beta, f.gamma);
  double z = 0.0, x = 0.0;
  for (std::size_t i = 0; i < 5; ++i) z += c[i] * zb[i];
  for (std::size_t i = 0; i < 4; ++i) x += c[5 + i] * xb[i];
  return {z, f.x_sign * x};
}

RftPlateForce rft_plate_force(const RftCoefficients& c, double length_m, double width_m, double attack_angle_rad, double centre_z_m,
                              double v_x, double v_z, int strips) {
  if (v_x == 0.0 && v_z == 0.0) return {0.0, 0.0};
  const RftAlpha a = rft_alpha(c, 0.0 - attack_angle_rad, std::atan2(0.0 - v_z, v_x));
  // Our own x is (cos b, 0, -sin b): a strip at s along it sits at centre_z - s sin b.
  const double ds = length_m / strips, drop = std::sin(attack_angle_rad);
  double buried = 0.0;  // the integral of |z| over the buried strips, per width
  for (int k = 0; k < strips; ++k) {
    const double s = -0.5 * length_m + (k + 0.5) * ds;
    const double depth = -(centre_z_m - s * drop);
    if (depth > 0.0) buried += depth * ds;
  }
  // Li's x points against ours.
  return {-a.x * buried * width_m, a.z * buried * width_m};
}

RftFit fit_rft(std::span<const RftSample> samples, const std::string& where) {
  if (samples.empty()) throw InputError(where, "(no samples)", "an RFT fit needs stresses at several orientations and directions");
  std::vector<std::array<double, 5>> z_rows;
  std::vector<std::array<double, 4>> x_rows;
  std::vector<double> z_rhs, x_rhs;
  RftFit fit;
  fit.beta_min_rad = fit.gamma_min_rad = INFINITY;
  fit.beta_max_rad = fit.gamma_max_rad = -INFINITY;
  for (const RftSample& s : samples) {
    if (!(s.depth_m > 0.0) || !std::isfinite(s.sigma_x_pa) || !std::isfinite(s.sigma_z_pa)) {
      throw InputError(where, fmt::format("a sample at depth {:g} m, stresses {:g}, {:g} Pa", s.depth_m, s.sigma_x_pa, s.sigma_z_pa),
                       "every sample must lie below the surface (depth > 0) with finite stresses");
    }
    const Folded f = fold(s.beta_rad, s.gamma_rad);
    z_rows.push_back(z_basis(f.beta, f.gamma));
    x_rows.push_back(x_basis(f.beta, f.gamma));
    z_rhs.push_back(s.sigma_z_pa / s.depth_m);
    x_rhs.push_back(f.x_sign * s.sigma_x_pa / s.depth_m);
    fit.beta_min_rad = std::min(fit.beta_min_rad, f.beta);
    fit.beta_max_rad = std::max(fit.beta_max_rad, f.beta);
    fit.gamma_min_rad = std::min(fit.gamma_min_rad, f.gamma);
    fit.gamma_max_rad = std::max(fit.gamma_max_rad, f.gamma);
  }
  std::array<bool, 5> z_free{};
  std::array<bool, 4> x_free{};
  const auto cz = least_squares(z_rows, z_rhs, z_free);
  const auto cx = least_squares(x_rows, x_rhs, x_free);
  for (std::size_t i = 0; i < 5; ++i) fit.coefficients[i] = cz[i];
  for (std::size_t i = 0; i < 4; ++i) fit.coefficients[5 + i] = cx[i];
  for (std::size_t i = 0; i < 9; ++i) {
    if (i < 5 ? z_free[i] : x_free[i - 5]) {
      fit.warnings.push_back(fmt::format("{} is not constrained by the samples' orientations and directions: set to 0", kRftCoefficientNames[i]));
    }
  }
  double sum2 = 0.0;
  for (const RftSample& s : samples) {
    const RftAlpha a = rft_alpha(fit.coefficients, s.beta_rad, s.gamma_rad);
    sum2 += std::pow(a.z - s.sigma_z_pa / s.depth_m, 2) + std::pow(a.x - s.sigma_x_pa / s.depth_m, 2);
  }
  fit.samples = samples.size();
  fit.rms_residual_n_m3 = std::sqrt(sum2 / (2.0 * static_cast<double>(samples.size())));
  fit.zeta_n_m3 = rft_alpha(fit.coefficients, 0.0, 0.5 * M_PI).z;
  if (samples.size() < 9) fit.warnings.push_back(fmt::format("{} samples for 9 coefficients: the map is not determined", samples.size()));
  return fit;
}

}  // namespace intrude
