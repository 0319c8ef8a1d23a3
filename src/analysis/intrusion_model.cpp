#include "analysis/intrusion_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace intrude {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Li, Zhang & Goldman (2013), supplementary table: the generic coefficients of alpha_z,
// as (m, n, cos coefficient A_mn, sin coefficient B_mn).
struct FourierTerm {
  int m, n;
  double a, b;
};
constexpr std::array<FourierTerm, 4> kAlphaZTerms{{{0, 0, 0.206, 0.0}, {1, 0, 0.169, 0.0}, {0, 1, 0.0, 0.358},
                                                   {1, 1, 0.0, 0.212}}};
constexpr FourierTerm kAlphaZMinusTerm{-1, 1, 0.0, 0.055};

}  // namespace

std::string shape_name(IntruderShapeKind shape) {
  switch (shape) {
    case IntruderShapeKind::rod: return "rod";
    case IntruderShapeKind::sphere: return "sphere";
    case IntruderShapeKind::cone: return "cone";
  }
  return "rod";
}

double rft_generic_alpha_z(double beta_rad) {
  const double gamma = kPi / 2.0;
  auto term = [&](const FourierTerm& t) {
    const double phase = 2.0 * kPi * (t.m * beta_rad / kPi + t.n * gamma / (2.0 * kPi));
    return t.a * std::cos(phase) + t.b * std::sin(phase);
  };
  double sum = term(kAlphaZMinusTerm);
  for (const FourierTerm& t : kAlphaZTerms) sum += term(t);
  return sum;
}

double rft_scale_from_alpha(double alpha, const ModelGrains& grains, double gravity_m_s2) {
  return 4.0 * alpha * grains.friction * grains.density_kg_m3 * gravity_m_s2 / kPi;
}

double rft_force(IntruderShapeKind shape, double zeta_N_m3, double diameter_m, double half_angle_rad, double depth_m) {
  if (depth_m <= 0.0) return 0.0;
  switch (shape) {
    case IntruderShapeKind::rod:
      // The face only: the side moves along itself (no leading surface).
      return zeta_N_m3 * rft_generic_alpha_z(0.0) * kPi * diameter_m * diameter_m / 4.0 * depth_m;
    case IntruderShapeKind::cone: {
      // Side tilted by pi/2 - half angle; area 2 pi s tan(theta) ds / cos(theta) at height s.
      const double t = std::tan(half_angle_rad) / std::cos(half_angle_rad);
      return zeta_N_m3 * rft_generic_alpha_z(kPi / 2.0 - half_angle_rad) * 2.0 * kPi * t * depth_m * depth_m * depth_m / 6.0;
    }
    case IntruderShapeKind::sphere: {
      // The lower half, element at polar angle theta from the bottom tilted by theta; midpoint
      // rule in theta.
      const double r = diameter_m / 2.0;
      constexpr int kSteps = 2000;
      const double h = (kPi / 2.0) / kSteps;
      double sum = 0.0;
      for (int i = 0; i < kSteps; ++i) {
        const double theta = (i + 0.5) * h;
        const double element_depth = depth_m - r * (1.0 - std::cos(theta));
        if (element_depth <= 0.0) break;
        sum += rft_generic_alpha_z(theta) * element_depth * 2.0 * kPi * r * r * std::sin(theta) * h;
      }
      return zeta_N_m3 * sum;
    }
  }
  return 0.0;
}

double predicted_force(const IntrusionModel& model, const PredictionQuery& q, double depth_m) {
  if (depth_m <= 0.0) return 0.0;
  if (q.shape == IntruderShapeKind::rod) {
    const RodForceParts p = rod_force_parts(model, q, depth_m);
    return p.collapse_N + p.transient_N;
  }
  const double zeta = rft_scale_from_alpha(model.constants.alpha.value, model.grains, q.gravity_m_s2);
  return rft_force(q.shape, zeta, q.diameter_m, q.half_angle_rad, depth_m);
}

RodForceParts rod_force_parts(const IntrusionModel& model, const PredictionQuery& q, double z) {
  if (z <= 0.0) return {};
  const ModelConstants& c = model.constants;
  const ModelGrains& g = model.grains;
  const double fz_scale = c.alpha.value * g.friction * g.density_kg_m3 * q.gravity_m_s2 * q.diameter_m * q.diameter_m;
  const double time_scale_m = q.speed_m_s * std::sqrt(q.diameter_m / q.gravity_m_s2);  // z at t~ = 1
  auto collapse = [&](double depth) {
    return fz_scale * depth * std::max(1.0, std::pow(c.crossover_t_tilde.value * time_scale_m / depth, c.collapse_exponent.value));
  };
  const double zp = c.peak_depth_m.value;
  const double peak = fz_scale * zp + c.peak_prefactor.value * g.density_kg_m3 * q.diameter_m * q.diameter_m *
                                          std::pow(q.speed_m_s, c.peak_exponent.value);
  const double top = std::max(peak, collapse(zp));
  if (z <= zp) return {top * z / zp, 0.0};
  return {collapse(z), (top - collapse(zp)) * std::exp(-(z - zp) / c.decay_length_m.value)};
}

std::vector<PredictionRow> predict(const IntrusionModel& model, const PredictionQuery& q) {
  // The band: each constant moved by its one sigma, the changes added in quadrature (the
  // constants' correlations are not kept).
  std::vector<IntrusionModel> moved;
  auto move = [&](Estimate ModelConstants::*member) {
    const Estimate e = model.constants.*member;
    if (!(e.uncertainty > 0.0) || !std::isfinite(e.uncertainty)) return;
    IntrusionModel m = model;
    (m.constants.*member).value = e.value + e.uncertainty;
    moved.push_back(m);
  };
  for (auto member : {&ModelConstants::alpha, &ModelConstants::crossover_t_tilde, &ModelConstants::collapse_exponent,
                      &ModelConstants::peak_prefactor, &ModelConstants::peak_exponent, &ModelConstants::peak_depth_m,
                      &ModelConstants::decay_length_m}) {
    move(member);
  }
  std::vector<PredictionRow> rows;
  const long n = std::lround(q.max_depth_m / q.row_depth_m);
  for (long i = 1; i <= n; ++i) {
    const double z = static_cast<double>(i) * q.row_depth_m;
    PredictionRow row;
    row.depth_m = z;
    row.time_s = z / q.speed_m_s;
    row.force_N = predicted_force(model, q, z);
    double variance = 0.0;
    for (const IntrusionModel& m : moved) variance += std::pow(predicted_force(m, q, z) - row.force_N, 2);
    row.force_low_N = row.force_N - std::sqrt(variance);
    row.force_high_N = row.force_N + std::sqrt(variance);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace intrude
