#include "analysis/coarse_grain.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

namespace {

// Beyond this many widths the Gaussian's tail (1e-9) is dropped.
constexpr double kCutoffWidths = 6.0;

double normal_cdf(double x) { return 0.5 * std::erfc(-x * M_SQRT1_2); }

// Fraction of a grain's kernel falling in z in [lo, hi].
double axial_fraction(double z, double lo, double hi, double w) { return normal_cdf((hi - z) / w) - normal_cdf((lo - z) / w); }

// Fraction falling in r in [lo, hi] (lo >= 0) of a Gaussian about r, reflected at r = 0.
double radial_fraction(double r, double lo, double hi, double w) {
  return normal_cdf((hi - r) / w) - normal_cdf((lo - r) / w) + normal_cdf((hi + r) / w) - normal_cdf((lo + r) / w);
}

// A grain in cylindrical coordinates about the axis.
struct CylindricalGrain {
  double r, z, volume, mass, p_r, p_theta, p_z;
};

CylindricalGrain cylindrical(const Particles& g, std::size_t i, const Domain& domain, const Axis& axis) {
  const Vec3 d = domain.displacement(g.position(i), {axis.x_m, axis.y_m, g.z[i]});
  const double r = std::hypot(d.x, d.y);
  const double cos_t = r > 0.0 ? d.x / r : 1.0, sin_t = r > 0.0 ? d.y / r : 0.0;
  const double m = g.mass[i];
  const double volume = 4.0 / 3.0 * M_PI * g.radius[i] * g.radius[i] * g.radius[i];
  return {r, g.z[i], volume, m, m * (g.motion[i].vx * cos_t + g.motion[i].vy * sin_t), m * (g.motion[i].vy * cos_t - g.motion[i].vx * sin_t), m * g.motion[i].vz};
}

void add_weighted(RegionSums& s, const CylindricalGrain& c, double weight) {
  s.volume_m3 += weight * c.volume;
  s.mass_kg += weight * c.mass;
  s.momentum_r += weight * c.p_r;
  s.momentum_theta += weight * c.p_theta;
  s.momentum_z += weight * c.p_z;
}

// Cumulative kernel fractions at the cell edges lo + k * h, k in [first, last]; outside the
// cut-off the fractions are 0 or 1.
void edge_fractions(double centre, double lo, double h, std::size_t n, double w, bool reflect, std::size_t& first,
                    std::size_t& last, std::vector<double>& cumulative) {
  const double reach = kCutoffWidths * w;
  const double a = std::floor((centre - reach - lo) / h), b = std::ceil((centre + reach - lo) / h);
  // Near the axis the reflected half reaches every cell from r = 0.
  first = reflect && centre <= reach ? 0 : static_cast<std::size_t>(std::clamp(a, 0.0, static_cast<double>(n)));
  last = static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(n)));
  cumulative.resize(last - first + 1);
  for (std::size_t k = first; k <= last; ++k) {
    const double edge = lo + static_cast<double>(k) * h;
    cumulative[k - first] = reflect ? radial_fraction(centre, 0.0, edge, w) : normal_cdf((edge - centre) / w);
  }
}

}  // namespace

double MeridianRegion::volume_m3() const { return M_PI * (r_hi_m * r_hi_m - r_lo_m * r_lo_m) * (z_hi_m - z_lo_m); }

double MeridianGrid::cell_volume_m3(std::size_t k) const {
  const double r0 = static_cast<double>(k) * cell_r_m, r1 = r0 + cell_r_m;
  return M_PI * (r1 * r1 - r0 * r0) * cell_z_m;
}

RegionSums coarse_grain_region(const Particles& grains, const Domain& domain, const Axis& axis, const MeridianRegion& region,
                               double w) {
  RegionSums sums;
  sums.region_volume_m3 = region.volume_m3();
  const double reach = kCutoffWidths * w;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    if (grains.z[i] < region.z_lo_m - reach || grains.z[i] > region.z_hi_m + reach) continue;
    const CylindricalGrain c = cylindrical(grains, i, domain, axis);
    if (c.r < region.r_lo_m - reach || c.r > region.r_hi_m + reach) continue;
    const double weight = radial_fraction(c.r, region.r_lo_m, region.r_hi_m, w) * axial_fraction(c.z, region.z_lo_m, region.z_hi_m, w);
    add_weighted(sums, c, weight);
  }
  return sums;
}

MeridianField coarse_grain_field(const Particles& grains, const Domain& domain, const Axis& axis, const MeridianGrid& grid,
                                 double w) {
  MeridianField field{grid, std::vector<RegionSums>(grid.n_r * grid.n_z)};
  const double r_max = static_cast<double>(grid.n_r) * grid.cell_r_m;
  const double z_hi = grid.z_lo_m + static_cast<double>(grid.n_z) * grid.cell_z_m;
  const double reach = kCutoffWidths * w;
  std::vector<double> radial, axial;
  std::size_t k0 = 0, k1 = 0, j0 = 0, j1 = 0;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    if (grains.z[i] < grid.z_lo_m - reach || grains.z[i] > z_hi + reach) continue;
    const CylindricalGrain c = cylindrical(grains, i, domain, axis);
    if (c.r > r_max + reach) continue;
    edge_fractions(c.r, 0.0, grid.cell_r_m, grid.n_r, w, true, k0, k1, radial);
    edge_fractions(c.z, grid.z_lo_m, grid.cell_z_m, grid.n_z, w, false, j0, j1, axial);
    for (std::size_t j = j0; j < j1; ++j) {
      const double wz = axial[j + 1 - j0] - axial[j - j0];
      if (wz == 0.0) continue;
      for (std::size_t k = k0; k < k1; ++k) add_weighted(field.cells[j * grid.n_r + k], c, wz * (radial[k + 1 - k0] - radial[k - k0]));
    }
  }
  for (std::size_t j = 0; j < grid.n_z; ++j) {
    for (std::size_t k = 0; k < grid.n_r; ++k) field.cells[j * grid.n_r + k].region_volume_m3 = grid.cell_volume_m3(k);
  }
  return field;
}

}  // namespace intrude
