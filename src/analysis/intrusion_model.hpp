#pragma once
// The reduced-order model of `intrude fit` and `intrude predict` (docs/predictor.md): the
// paper's laws as one force curve F(z; v0, D, g) for a flat rod, and resistive force theory
// with its scale taken from alpha for the sphere and the cone.
//
// Rod: below the peak depth z_p, F(z) = C(z) + [F_peak - C(z_p)]+ exp(-(z - z_p) / l), with the
// collapse C(z) = F_z(z) max(1, (t~_c / t~)^m), F_z = alpha mu rho_g g D^2 z and
// t~ = (z / v0) sqrt(g / D): F / F_z a function of t~ alone that joins 1 at t~_c (the paper's
// Fig. 3b), and the impact peak F_peak = F_z(z_p) + a rho_g D^2 v0^n (v0 in m/s) decaying over l.
// Above z_p the force rises linearly from 0 to max(F_peak, C(z_p)).
#include <string>
#include <vector>

#include "analysis/curve_fits.hpp"

namespace intrude {

enum class IntruderShapeKind { rod, sphere, cone };

struct ModelGrains {
  double friction = 0.3;
  double density_kg_m3 = 3000.0;
  double diameter_m = 0.002;
};

struct ModelConstants {
  Estimate alpha;              // F_z = alpha mu rho_g g D^2 z
  Estimate crossover_t_tilde;  // t~_c, where F / F_z joins 1
  Estimate collapse_exponent;  // m: F / F_z = (t~_c / t~)^m before t~_c
  Estimate peak_prefactor;     // a: F_peak - F_z(z_p) = a rho_g D^2 v0^n, v0 in m/s
  Estimate peak_exponent;      // n
  bool peak_exponent_assumed = false;  // n = 2 (the paper's) when the studies had one speed
  Estimate peak_depth_m;       // z_p
  Estimate decay_length_m;     // l
};

// What the model was fitted to; predict warns outside it.
struct ModelRange {
  double speed_min_m_s = 0.0, speed_max_m_s = 0.0;
  double diameter_min_m = 0.0, diameter_max_m = 0.0;
  double gravity_min_m_s2 = 0.0, gravity_max_m_s2 = 0.0;
  double max_depth_m = 0.0;  // the deepest fitted curve
};

struct IntrusionModel {
  ModelGrains grains;
  ModelConstants constants;
  ModelRange range;
};

struct PredictionQuery {
  double speed_m_s = 0.5;
  double diameter_m = 0.02;
  double gravity_m_s2 = 9.81;
  IntruderShapeKind shape = IntruderShapeKind::rod;
  double half_angle_rad = 0.5235987755982988;  // cone, 30 degrees
  double max_depth_m = 0.05;
  double row_depth_m = 2e-4;
};

struct PredictionRow {
  double depth_m = 0.0, time_s = 0.0, force_N = 0.0;
  double force_low_N = 0.0, force_high_N = 0.0;  // +- 1 sigma
};

// Rows from depth row_depth_m down to max_depth_m, time from first contact (z / v0).
std::vector<PredictionRow> predict(const IntrusionModel& model, const PredictionQuery& query);

// The force without its band at one depth (the building block of predict and of the fit).
double predicted_force(const IntrusionModel& model, const PredictionQuery& query, double depth_m);

// The rod's force split into the collapse C(z) and the impact transient above it (below z_p).
struct RodForceParts {
  double collapse_N = 0.0, transient_N = 0.0;
};
RodForceParts rod_force_parts(const IntrusionModel& model, const PredictionQuery& query, double depth_m);

// Resistive force theory (Li, Zhang & Goldman, Science 2013): the generic vertical stress
// coefficient of a surface element tilted by beta from horizontal, moving straight down
// (gamma = pi/2), from the 9 Fourier coefficients; 1 for a horizontal plate.
double rft_generic_alpha_z(double beta_rad);
// zeta from alpha, so that RFT gives F_z for a flat plate of diameter D: 4 alpha mu rho_g g / pi.
double rft_scale_from_alpha(double alpha, const ModelGrains& grains, double gravity_m_s2);
// The quasi-static RFT force on the leading surface of an axisymmetric intruder whose lowest
// point is depth_m below the surface (the rod's face, the sphere's lower half, the cone's side).
double rft_force(IntruderShapeKind shape, double zeta_N_m3, double diameter_m, double half_angle_rad, double depth_m);

std::string shape_name(IntruderShapeKind shape);

}  // namespace intrude
