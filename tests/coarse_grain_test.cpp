// Axisymmetric coarse-graining against configurations whose fields are known exactly: a simple
// cubic lattice (phi = pi/6), a uniform velocity, the volume integral, a rigid rotation, and a
// periodic box seen from an axis on its edge.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/coarse_grain.hpp"

namespace intrude {
namespace {

constexpr double kSpacing = 0.002, kRadius = 0.001, kBox = 0.04, kWidth = 0.001;

// Touching spheres on a simple cubic lattice filling a periodic 4 x 4 cm column, 4 cm tall.
Particles lattice() {
  Particles p;
  const int n = static_cast<int>(kBox / kSpacing);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        GrainInit g;
        g.position = {-0.5 * kBox + (i + 0.5) * kSpacing, -0.5 * kBox + (j + 0.5) * kSpacing, (k + 0.5) * kSpacing};
        g.radius = kRadius;
        g.density = 3000.0;
        p.add(g);
      }
    }
  }
  return p;
}

Domain periodic_column() { return {{-0.5 * kBox, -0.5 * kBox, 0.0}, {0.5 * kBox, 0.5 * kBox, kBox}, {true, true, false}}; }

MeridianGrid grid(double r_max, double z_lo, double z_hi) {
  MeridianGrid g;
  g.cell_r_m = g.cell_z_m = 0.001;
  g.n_r = static_cast<std::size_t>(std::lround(r_max / g.cell_r_m));
  g.n_z = static_cast<std::size_t>(std::lround((z_hi - z_lo) / g.cell_z_m));
  g.z_lo_m = z_lo;
  return g;
}

const double kLatticePhi = M_PI / 6.0;

TEST(CoarseGrain, LatticeGivesItsPackingFractionAwayFromTheAxis) {
  const Particles p = lattice();
  const MeridianField f = coarse_grain_field(p, periodic_column(), {}, grid(0.018, 0.01, 0.03), kWidth);
  int checked = 0;
  for (std::size_t j = 0; j < f.grid.n_z; ++j) {
    for (std::size_t k = 0; k < f.grid.n_r; ++k) {
      if (f.grid.r_center(k) < 3.0 * kWidth) continue;
      EXPECT_NEAR(f.at(j, k).packing_fraction(), kLatticePhi, 0.02 * kLatticePhi) << "r = " << f.grid.r_center(k);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
  const RegionSums region = coarse_grain_region(p, periodic_column(), {}, {0.005, 0.015, 0.01, 0.03}, kWidth);
  EXPECT_NEAR(region.packing_fraction(), kLatticePhi, 0.005 * kLatticePhi);
}

TEST(CoarseGrain, VolumeIntegralEqualsTheGrainVolume) {
  const Particles p = lattice();
  // The grid reaches past every grain (the box corner is 2.83 cm from the axis) by > 6 widths.
  const MeridianField f = coarse_grain_field(p, periodic_column(), {}, grid(0.04, -0.01, 0.05), kWidth);
  double field_volume = 0.0, field_mass = 0.0;
  for (std::size_t j = 0; j < f.grid.n_z; ++j) {
    for (std::size_t k = 0; k < f.grid.n_r; ++k) {
      field_volume += f.at(j, k).packing_fraction() * f.grid.cell_volume_m3(k);
      field_mass += f.at(j, k).mass_kg;
    }
  }
  double volume = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    volume += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
    mass += p.mass[i];
  }
  EXPECT_NEAR(field_volume / volume, 1.0, 1e-8);
  EXPECT_NEAR(field_mass / mass, 1.0, 1e-8);
}

TEST(CoarseGrain, UniformVerticalVelocityIsRecoveredExactly) {
  Particles p = lattice();
  for (std::size_t i = 0; i < p.size(); ++i) p.set_velocity(i, {0.0, 0.0, -0.37});
  const MeridianField f = coarse_grain_field(p, periodic_column(), {}, grid(0.018, 0.005, 0.035), kWidth);
  for (const RegionSums& c : f.cells) {
    ASSERT_GT(c.mass_kg, 0.0);
    EXPECT_NEAR(c.velocity_z(), -0.37, 1e-12);
    EXPECT_NEAR(c.velocity_r(), 0.0, 1e-12);
    EXPECT_NEAR(c.velocity_theta(), 0.0, 1e-12);
  }
}

TEST(CoarseGrain, HorizontalUniformVelocityAveragesOutOnRings) {
  Particles p = lattice();
  for (std::size_t i = 0; i < p.size(); ++i) p.set_velocity(i, {0.2, -0.1, 0.05});
  const RegionSums ring = coarse_grain_region(p, periodic_column(), {}, {0.005, 0.015, 0.01, 0.03}, kWidth);
  EXPECT_NEAR(ring.velocity_z(), 0.05, 1e-12);
  EXPECT_NEAR(ring.velocity_r(), 0.0, 1e-3 * 0.2);
  EXPECT_NEAR(ring.velocity_theta(), 0.0, 1e-3 * 0.2);
}

// v = omega x r about the axis. A Gaussian of width w about a density proportional to r has
// mean r' r'^2-weighted: the cell [a, b] sees v_theta = omega (int (r^2 + w^2) dr) / (int r dr).
TEST(CoarseGrain, RigidRotationGivesOmegaR) {
  Particles p = lattice();
  const double omega = 5.0;
  for (std::size_t i = 0; i < p.size(); ++i) p.set_velocity(i, {-omega * p.y[i], omega * p.x[i], 0.0});
  const MeridianField f = coarse_grain_field(p, periodic_column(), {}, grid(0.018, 0.01, 0.03), kWidth);
  int checked = 0;
  for (std::size_t j = 0; j < f.grid.n_z; ++j) {
    for (std::size_t k = 0; k < f.grid.n_r; ++k) {
      const double a = static_cast<double>(k) * f.grid.cell_r_m, b = a + f.grid.cell_r_m, r = f.grid.r_center(k);
      if (r < 3.0 * kWidth) continue;
      const double expected = omega * ((b * b * b - a * a * a) / 3.0 + kWidth * kWidth * (b - a)) / (0.5 * (b * b - a * a));
      EXPECT_NEAR(f.at(j, k).velocity_theta(), expected, 0.01 * expected) << "r = " << r;
      EXPECT_NEAR(f.at(j, k).velocity_theta(), omega * r, 0.05 * omega * r + omega * kWidth * kWidth / r);
      EXPECT_NEAR(f.at(j, k).velocity_r(), 0.0, 1e-3 * omega * r);
      EXPECT_NEAR(f.at(j, k).velocity_z(), 0.0, 1e-15);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(CoarseGrain, PeriodicImagesAreIncluded) {
  const Particles p = lattice();
  // An axis on the box's edge: half of every ring lies in the periodic image.
  const Axis edge{0.5 * kBox, 0.0};
  const RegionSums ring = coarse_grain_region(p, periodic_column(), edge, {0.005, 0.015, 0.01, 0.03}, kWidth);
  EXPECT_NEAR(ring.packing_fraction(), kLatticePhi, 0.005 * kLatticePhi);
  const Domain walled{{-0.5 * kBox, -0.5 * kBox, 0.0}, {0.5 * kBox, 0.5 * kBox, kBox}, {false, false, false}};
  EXPECT_LT(coarse_grain_region(p, walled, edge, {0.005, 0.015, 0.01, 0.03}, kWidth).packing_fraction(), 0.6 * kLatticePhi);
}

}  // namespace
}  // namespace intrude
