// Resistive-force theory on any surface (analysis/rft_surface.hpp, geometry/solid_patches.hpp):
// Li, Zhang & Goldman's generic map (zeta = 1 N/m^3) summed over the patches of a rod, a sphere
// and a plate, against integrals worked out by hand below.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "analysis/rft_fit.hpp"
#include "analysis/rft_surface.hpp"
#include "geometry/solid_patches.hpp"

namespace intrude {
namespace {

double total_area(const std::vector<SurfacePatch>& patches, int face) {
  double a = 0.0;
  for (const SurfacePatch& p : patches) a += p.face == face ? p.area_m2 : 0.0;
  return a;
}

// The cuts keep each surface's exact area: pi r^2 and 2 pi r h for the rod, 4 pi r^2 for the
// sphere, pi r^2 / sin(a) (r = h tan a) for the cone.
TEST(SolidPatches, AreasAreExact) {
  const double r = 0.01, h = 0.03, a = 0.5;
  const auto rod = rod_patches(r, h, 8, 12, 16);
  EXPECT_NEAR(total_area(rod, 0), M_PI * r * r, 1e-15);
  EXPECT_NEAR(total_area(rod, 1), 2.0 * M_PI * r * h, 1e-15);
  EXPECT_NEAR(total_area(sphere_patches(r, 9, 16), 0), 4.0 * M_PI * r * r, 1e-15);
  const double top = h * std::tan(a);
  EXPECT_NEAR(total_area(cone_patches(a, h, 10, 16), 0), M_PI * top * top / std::sin(a), 1e-14);
}

// A rod pushed down with its bottom at depth h: only the bottom disk leads (the side moves
// along itself), every patch of it a flat plate pushed down, alpha_z(0, pi/2) = A00 + A10 + B11
// + B01 + B-11 = 1 and alpha_x = C-11 = 0.007 along -x (Li's x against our x when no direction is
// horizontal): F = pi r^2 h (-0.007, 0, 1).
TEST(RftSurface, RodPushedDownFeelsOnlyItsBottom) {
  const double r = 0.01, h = 0.04;
  const auto rod = rod_patches(r, h + 0.01, 16, 40, 64);
  const RftLoad l = rft_surface_load(kLiGenericMap, rod, {0.0, 0.0, -h}, {0.0, 0.0, -0.2}, {});
  const double disk = M_PI * r * r * h;
  EXPECT_NEAR(l.force_N.z, disk, 1e-12 * disk);
  EXPECT_NEAR(l.force_N.x, -0.007 * disk, 1e-12 * disk);
  EXPECT_NEAR(l.force_N.y, 0.0, 1e-15);
}

// A sphere of radius R, its centre at depth H > R, pushed down. Its lower half leads; a patch
// at polar angle t from the bottom pole is a plate tilted by t pushed down, alpha_z(t, pi/2) =
// a + b cos 2t with a = A00 + B01 = 0.564, b = A10 + B11 + B-11 = 0.436, at depth H + R cos t:
//   F_z = int_0^{pi/2} (a + b cos 2t)(H + R cos t) 2 pi R^2 sin t dt
//       = 2 pi R^2 [(a - b)(H + R/2) + 2 b (H/3 + R/4)]   (u = cos t).
// The horizontal stresses point along each patch's own horizontal normal and cancel around it.
TEST(RftSurface, SpherePushedDownMatchesTheIntegral) {
  const double R = 0.01, H = 0.03, a = 0.564, b = 0.436;
  const RftLoad l = rft_surface_load(kLiGenericMap, sphere_patches(R, 128, 128), {0.0, 0.0, -H}, {0.0, 0.0, -0.5}, {});
  const double expected = 2.0 * M_PI * R * R * ((a - b) * (H + 0.5 * R) + 2.0 * b * (H / 3.0 + 0.25 * R));
  EXPECT_NEAR(l.force_N.z, expected, 1e-4 * expected);
  EXPECT_NEAR(l.force_N.x, 0.0, 1e-12 * expected);
  EXPECT_NEAR(l.force_N.y, 0.0, 1e-12 * expected);
  EXPECT_NEAR(norm(l.torque_N_m), 0.0, 1e-12 * expected * R);
}

// A rod dragged along +x with its bottom at depth h: the front half of its side leads (the
// bottom moves along itself), each side patch at azimuth p a vertical plate dragged sideways
// over its frontal width: alpha(-pi/2, 0) = (A00 - A10, C11 cos(-pi) + C01) = (0.037, 0.377),
// over the frontal area 2 r times the depth integral h^2 / 2.
TEST(RftSurface, RodDraggedSidewaysFeelsItsFrontalWidth) {
  const double r = 0.01, h = 0.03;
  const RftLoad l = rft_surface_load(kLiGenericMap, rod_patches(r, h, 4, 120, 128), {0.0, 0.0, -h}, {0.05, 0.0, 0.0}, {});
  const double frontal = 2.0 * r * 0.5 * h * h;
  EXPECT_NEAR(l.force_N.x, -0.377 * frontal, 1e-3 * 0.377 * frontal);
  EXPECT_NEAR(l.force_N.z, 0.037 * frontal, 1e-3 * 0.037 * frontal);
  EXPECT_NEAR(l.force_N.y, 0.0, 1e-12 * frontal);
}

// One patch, the leading face of a buried tilted plate moving in the x-z plane, feels what the
// plate of rft_plate_force feels, moving towards +x or -x (the map's mirror symmetry, which
// rft_plate_force reaches through the fold and the patch through its own frame).
TEST(RftSurface, OnePatchIsThePlate) {
  const double L = 0.03, W = 0.02, centre_z = -0.05, b = 30.0 * M_PI / 180.0;
  const Vec3 bottom{-std::sin(b), 0.0, -std::cos(b)};
  for (const double vx : {0.05, -0.05}) {
    const Vec3 v{vx, 0.0, -0.08};
    const RftPlateForce plate = rft_plate_force(kLiGenericMap, L, W, b, centre_z, v.x, v.z, 64);
    const Vec3 patch = rft_patch_force(kLiGenericMap, bottom, L * W, -centre_z, v);
    EXPECT_NEAR(patch.x, plate.force_x_N, 1e-14) << "vx " << vx;
    EXPECT_NEAR(patch.z, plate.force_z_N, 1e-14) << "vx " << vx;
    EXPECT_EQ(patch.y, 0.0);
    // Its other face trails, and above the surface nothing pushes.
    EXPECT_EQ(norm(rft_patch_force(kLiGenericMap, -bottom, L * W, -centre_z, v)), 0.0);
    EXPECT_EQ(norm(rft_patch_force(kLiGenericMap, bottom, L * W, -0.001, v)), 0.0);
  }
}

// The inverse (a fit from a stress map): patches facing every way, moving every way, each
// given the map's own force, give back samples from which the fit recovers the map. The
// coefficients are made up, not Li's, so that no symmetry of Li's can hide an error.
TEST(RftSurface, PatchSamplesOfAMapFitBackToIt) {
  const RftCoefficients truth{1.1, 0.4, -0.3, 0.7, 0.2, -0.5, 0.6, 0.15, 0.25};
  std::vector<RftSample> samples;
  for (int i = 0; i < 24; ++i) {
    const double polar = M_PI * (i + 0.5) / 24.0, azimuth = 0.9 * i;
    const Vec3 n{std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), -std::cos(polar)};
    for (int j = 0; j < 12; ++j) {
      const double g = -M_PI + 2.0 * M_PI * (j + 0.5) / 12.0;
      const Vec3 u{0.1 * std::cos(g) * std::cos(0.3 * j), 0.1 * std::cos(g) * std::sin(0.3 * j), 0.1 * std::sin(g)};
      const double area = 1e-5, depth = 0.02 + 0.001 * j;
      const std::optional<RftSample> s = rft_patch_sample(n, area, depth, u, rft_patch_force(truth, n, area, depth, u));
      EXPECT_EQ(s.has_value(), dot(n, u) > 0.0);
      if (s) samples.push_back(*s);
    }
  }
  ASSERT_GT(samples.size(), 100u);
  const RftFit fit = fit_rft(samples, "test");
  for (std::size_t k = 0; k < 9; ++k) EXPECT_NEAR(fit.coefficients[k], truth[k], 1e-9) << kRftCoefficientNames[k];
  EXPECT_LT(fit.rms_residual_n_m3, 1e-9);
}

}  // namespace
}  // namespace intrude
