// Resistive-force theory's Fourier map (analysis/rft_fit.hpp): Li, Zhang & Goldman's generic
// coefficients give the values their paper and issue 29 quote (worked out by hand below);
// the least-squares fit recovers known coefficients from synthetic stresses, says which
// coefficients a set of samples cannot constrain, and refuses samples it cannot use.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/rft_fit.hpp"
#include "core/error.hpp"

namespace intrude {
namespace {

// By hand from the series: at (beta, gamma) = (pi/4, pi/2), cos 2b = 0, sin(2b + g) = sin pi =
// 0, sin g = 1, sin(-2b + g) = 0: alpha_z = A00 + B01 = 0.564; alpha_x = -C11 + D10 = 0.212.
TEST(RftMap, LiGenericValues) {
  const double q = 0.25 * M_PI, h = 0.5 * M_PI;
  struct Case {
    double beta, gamma, z, x;
  } cases[] = {
      {0.0, h, 1.0, 0.007},        // flat plate pushed down: zeta = 0.206 + 0.169 + 0.212 + 0.358 + 0.055; C-11
      {q, h, 0.564, 0.212},        // tilted +45 pushed down
      {-q, h, 0.564, -0.212},      // tilted -45: alpha_x follows the tilt
      {h, h, 0.128, -0.007},       // vertical plate pushed down: 0.206 - 0.169 - 0.212 + 0.358 - 0.055; -C-11
      {0.0, -h, -0.25, -0.007},    // flat plate pulled up: 0.375 - 0.625; -C-11
      {h, 0.0, 0.037, 0.377},      // vertical plate dragged sideways: -C11 + C01
      {0.0, 0.0, 0.375, 0.129},    // flat plate dragged edgewise: A00 + A10; C11 + C01
  };
  for (const Case& c : cases) {
    const RftAlpha a = rft_alpha(kLiGenericMap, c.beta, c.gamma);
    EXPECT_NEAR(a.z, c.z, 1e-12) << c.beta << " " << c.gamma;
    EXPECT_NEAR(a.x, c.x, 1e-12) << c.beta << " " << c.gamma;
  }
}

// Li et al.'s symmetry: moving the other way horizontally mirrors the plate; beta is an angle
// modulo pi (the plate has no front).
TEST(RftMap, SymmetryOutsideTheQuarter) {
  for (double b : {-1.2, -0.4, 0.3, 1.1}) {
    for (double g : {-0.9, 0.2, 1.3}) {
      const RftAlpha a = rft_alpha(kLiGenericMap, b, g);
      const RftAlpha mirrored = rft_alpha(kLiGenericMap, -b, M_PI - g);
      EXPECT_NEAR(mirrored.z, a.z, 1e-12);
      EXPECT_NEAR(mirrored.x, -a.x, 1e-12);
      const RftAlpha turned = rft_alpha(kLiGenericMap, b + M_PI, g);
      EXPECT_NEAR(turned.z, a.z, 1e-12);
      EXPECT_NEAR(turned.x, a.x, 1e-12);
    }
  }
}

// Stresses made from known coefficients (and a known zeta) at plates of 7 tilts moving in 9
// directions, some beyond +-pi/2 and at several depths: the fit returns the coefficients.
TEST(RftFit, RecoversKnownCoefficients) {
  const RftCoefficients truth{5.1e4, 3.9e4, 6.2e4, 8.8e4, 1.1e4, -2.7e4, 6.0e4, 0.3e4, 2.2e4};
  std::vector<RftSample> samples;
  int k = 0;
  for (double b = -1.5; b <= 1.51; b += 0.5) {
    for (double g = -2.8; g <= 2.81; g += 0.7) {
      const double depth = 0.01 + 0.005 * (k++ % 4);
      const RftAlpha a = rft_alpha(truth, b, g);
      samples.push_back({b, g, depth, a.x * depth, a.z * depth});
    }
  }
  const RftFit fit = fit_rft(samples, "test");
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(fit.coefficients[i], truth[i], 1e-6 * 1e4) << kRftCoefficientNames[i];
  EXPECT_NEAR(fit.zeta_n_m3, truth[0] + truth[1] + truth[2] + truth[3] + truth[4], 1e-6);
  EXPECT_LT(fit.rms_residual_n_m3, 1e-6);
  EXPECT_TRUE(fit.warnings.empty());
}

// Only plates pushed straight down (gamma = pi/2): sin g = 1 and cos g = 0 throughout, so B01
// cannot be told from A00, nor C01 from nothing; the fit says so instead of inventing them.
TEST(RftFit, NamesWhatTheSamplesCannotConstrain) {
  std::vector<RftSample> samples;
  for (double b : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    const RftAlpha a = rft_alpha(kLiGenericMap, b, 0.5 * M_PI);
    samples.push_back({b, 0.5 * M_PI, 0.02, a.x * 0.02, a.z * 0.02});
  }
  const RftFit fit = fit_rft(samples, "test");
  EXPECT_FALSE(fit.warnings.empty());
  // What it does give is the data back.
  for (const RftSample& s : samples) {
    const RftAlpha a = rft_alpha(fit.coefficients, s.beta_rad, s.gamma_rad);
    EXPECT_NEAR(a.z * s.depth_m, s.sigma_z_pa, 1e-9);
    EXPECT_NEAR(a.x * s.depth_m, s.sigma_x_pa, 1e-9);
  }
}

TEST(RftFit, RefusesSamplesItCannotUse) {
  EXPECT_THROW(fit_rft({}, "runs"), InputError);
  const RftSample above{0.0, 0.5 * M_PI, 0.0, 0.0, 1.0};
  EXPECT_THROW(fit_rft(std::vector<RftSample>{above}, "runs"), InputError);
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

// A 4 x 2 cm plate, its centre 3 cm deep, in Li's generic map (zeta = 1 N/m^3 here): pushed
// down flat it feels zeta A |z| = 0.08 * 0.03 up (by hand); tilted +45 (its +x end down: Li's
// beta = -45) 0.564 zeta A |z| up and 0.212 zeta A |z| along +x (the grains push on its bottom
// face along its inward normal); pulled up, 0.25 zeta A |z| down.
TEST(RftPlate, ForcesOfTheGenericMapByHand) {
  const double a = 0.04 * 0.02, z = -0.03;
  const RftPlateForce flat = rft_plate_force(kLiGenericMap, 0.04, 0.02, 0.0, z, 0.0, -0.1);
  EXPECT_NEAR(flat.force_z_N, a * 0.03, 1e-12);
  EXPECT_NEAR(flat.force_x_N, -0.007 * a * 0.03, 1e-12);
  const RftPlateForce tilted = rft_plate_force(kLiGenericMap, 0.04, 0.02, 0.25 * M_PI, z, 0.0, -0.1);
  EXPECT_NEAR(tilted.force_z_N, 0.564 * a * 0.03, 1e-12);
  EXPECT_NEAR(tilted.force_x_N, 0.212 * a * 0.03, 1e-12);
  const RftPlateForce up = rft_plate_force(kLiGenericMap, 0.04, 0.02, 0.0, z, 0.0, 0.1);
  EXPECT_NEAR(up.force_z_N, -0.25 * a * 0.03, 1e-12);
}

// Half buried: a vertical plate 4 cm long with its centre at the surface has its lower half
// below, at depths 0 to 2 cm: the integral of |z| over it is W (0.02)^2 / 2 (by hand).
TEST(RftPlate, OnlyTheBuriedPartCounts) {
  const RftPlateForce f = rft_plate_force(kLiGenericMap, 0.04, 0.02, 0.5 * M_PI, 0.0, 0.1, 0.0, 4000);
  const double integral = 0.02 * 0.02 * 0.02 / 2.0;
  EXPECT_NEAR(f.force_x_N, -0.377 * integral, 1e-9 * integral);  // dragged along +x: held back
  EXPECT_NEAR(f.force_z_N, 0.037 * integral, 1e-9 * integral);
}

}  // namespace
}  // namespace intrude
