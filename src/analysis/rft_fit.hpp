#pragma once
// Resistive-force theory (RFT) for granular media, in the form of Li, Zhang & Goldman
// (Science 339, 1408, 2013): a surface element at depth |z| below the free surface, its
// orientation beta and its direction of motion gamma, feels the stresses
//   sigma_z = alpha_z(beta, gamma) |z|,   sigma_x = alpha_x(beta, gamma) |z|
// (zero above the surface), with the leading terms of a Fourier series
//   alpha_z = A00 + A10 cos 2b + B11 sin(2b + g) + B01 sin g + B-11 sin(-2b + g)
//   alpha_x = C11 cos(2b + g) + C01 cos g + C-11 sin(-2b + g) + D10 sin 2b
// for gamma in [-pi/2, pi/2], and the symmetry Li et al. give elsewhere: beta is taken modulo
// pi into [-pi/2, pi/2]; a gamma beyond +-pi/2 is mirrored (b, g) -> (-b, +-pi - g), which
// keeps alpha_z and flips alpha_x.
// Li's angles, not the scenario's: beta is the element's angle to the horizontal, gamma the
// angle of its velocity below the horizontal (gamma = +pi/2 moving straight down), both in
// the plane of the motion; alpha_x is along the element's horizontal direction of motion, and
// a positive alpha_z pushes the element up. zeta, the scale, is alpha_z(0, pi/2): the flat plate
// pushed down. Li's generic coefficients (the map in units of zeta) are kLiGenericMap.
#include <array>
#include <span>
#include <string>
#include <vector>

namespace intrude {

// A00, A10, B11, B01, B-11, C11, C01, C-11, D10.
using RftCoefficients = std::array<double, 9>;

inline constexpr RftCoefficients kLiGenericMap{0.206, 0.169, 0.212, 0.358, 0.055, -0.124, 0.253, 0.007, 0.088};
inline constexpr const char* kRftCoefficientNames[9] = {"A00", "A10", "B11", "B01", "B-11", "C11", "C01", "C-11", "D10"};

struct RftAlpha {
  double z, x;
};

RftAlpha rft_alpha(const RftCoefficients& c, double beta_rad, double gamma_rad);

// One measured element: its angles, its depth below the surface (|z| > 0) and its stresses
// (sigma_x along the horizontal direction of motion, sigma_z up), Pa.
struct RftSample {
  double beta_rad, gamma_rad, depth_m, sigma_x_pa, sigma_z_pa;
};

struct RftFit {
  RftCoefficients coefficients{};  // N/m^3 (stress per depth)
  double zeta_n_m3 = 0.0;          // alpha_z(0, pi/2) of the fit
  double rms_residual_n_m3 = 0.0;  // over both components of every sample, per depth
  std::size_t samples = 0;
  double beta_min_rad = 0.0, beta_max_rad = 0.0, gamma_min_rad = 0.0, gamma_max_rad = 0.0;  // after the symmetry
  std::vector<std::string> warnings;  // coefficients the samples do not constrain, ...
};

// A plate of length L and width W in our x-z plane (its own y along the world's y), tilted by
// attack_angle (our sign: > 0 turns its +x end down), its centre at height centre_z (the free
// surface at 0), moving with velocity (v_x, v_z): the map's force on it, in our axes, as the
// sum over `strips` strips across its length, each at its own depth (so a plate partly above the
// surface feels only its buried part). The conversion to Li's angles is docs/rft.md's.
struct RftPlateForce {
  double force_x_N, force_z_N;
};
RftPlateForce rft_plate_force(const RftCoefficients& c, double length_m, double width_m, double attack_angle_rad, double centre_z_m,
                              double v_x, double v_z, int strips = 256);

// Least squares on sigma / |z| (the series is linear in its nine coefficients): alpha_z's five
// from sigma_z, alpha_x's four from sigma_x. A coefficient whose basis function the samples
// do not tell apart from the others is set to 0 and named in the warnings. Throws
// InputError (key `where`) for no sample or a sample at depth <= 0.
RftFit fit_rft(std::span<const RftSample> samples, const std::string& where);

}  // namespace intrude
