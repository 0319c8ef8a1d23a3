#pragma once
// Axisymmetric coarse-graining about a vertical axis. Each grain's volume, mass and momentum
// are spread in the meridian plane (r, z) by a Gaussian of standard deviation w, reflected at
// r = 0 so that nothing is lost on the axis; a cell's value is what falls into it divided by
// the cell's volume (an annulus). Summed over a grid that covers the grains, the fields
// therefore hold exactly the grains' volume, mass and momentum. Radii are measured with the
// minimum image, so periodic images are included.
#include <cstddef>
#include <vector>

#include "core/particles.hpp"
#include "core/domain.hpp"

namespace intrude {

struct Axis {
  double x_m = 0.0, y_m = 0.0;  // a vertical line
};

// A region of the meridian plane: r in [r_lo, r_hi], z in [z_lo, z_hi] (heights, m).
struct MeridianRegion {
  double r_lo_m, r_hi_m, z_lo_m, z_hi_m;
  double volume_m3() const;
};

// Kernel-weighted sums over one region.
struct RegionSums {
  double volume_m3 = 0.0;      // grain volume falling in the region
  double mass_kg = 0.0;
  double momentum_r = 0.0, momentum_theta = 0.0, momentum_z = 0.0;  // kg m/s
  double region_volume_m3 = 0.0;

  double packing_fraction() const { return region_volume_m3 > 0.0 ? volume_m3 / region_volume_m3 : 0.0; }
  // Mass-weighted mean velocity, m/s (0 where the region holds no mass).
  double velocity_r() const { return mass_kg > 0.0 ? momentum_r / mass_kg : 0.0; }
  double velocity_theta() const { return mass_kg > 0.0 ? momentum_theta / mass_kg : 0.0; }
  double velocity_z() const { return mass_kg > 0.0 ? momentum_z / mass_kg : 0.0; }
};

RegionSums coarse_grain_region(const Particles& grains, const Domain& domain, const Axis& axis, const MeridianRegion& region,
                               double kernel_width_m);

// Cells [r_k, r_k + dr] x [z_j, z_j + dz], r from 0, z from z_lo; index j * n_r + k.
struct MeridianGrid {
  std::size_t n_r = 0, n_z = 0;
  double cell_r_m = 0.0, cell_z_m = 0.0, z_lo_m = 0.0;
  double r_center(std::size_t k) const { return (static_cast<double>(k) + 0.5) * cell_r_m; }
  double z_center(std::size_t j) const { return z_lo_m + (static_cast<double>(j) + 0.5) * cell_z_m; }
  double cell_volume_m3(std::size_t k) const;
};

struct MeridianField {
  MeridianGrid grid;
  std::vector<RegionSums> cells;  // one per cell, index j * n_r + k
  const RegionSums& at(std::size_t j, std::size_t k) const { return cells[j * grid.n_r + k]; }
};

MeridianField coarse_grain_field(const Particles& grains, const Domain& domain, const Axis& axis, const MeridianGrid& grid,
                                 double kernel_width_m);

}  // namespace intrude
