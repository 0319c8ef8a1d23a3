#include "analysis/paper_statistics.hpp"

#include <cmath>
#include <limits>

namespace intrude {

PaperStatistics paper_statistics(const Particles& grains, const Domain& domain, const StatisticsGeometry& g, double tip_z,
                                 double v0) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double D = g.rod_diameter_m, d = g.grain_diameter_m, w = g.kernel_width_m;
  PaperStatistics s{};
  // One grain diameter thick, centred one diameter below the rod's bottom: clear of the layer
  // that any flat face orders, which would read low whatever the flow does.
  const double layer_lo = tip_z - 1.5 * d, layer_hi = tip_z - 0.5 * d;
  s.phi_center = coarse_grain_region(grains, domain, g.axis, {0.0, 0.25 * D, layer_lo, layer_hi}, w).packing_fraction();
  s.phi_edge = coarse_grain_region(grains, domain, g.axis, {0.5 * (D - d), 0.5 * (D + d), layer_lo, layer_hi}, w).packing_fraction();
  const double annulus_top = g.surface_z_m - g.annulus_top_depth_m;
  if (tip_z < annulus_top) {
    const RegionSums a = coarse_grain_region(grains, domain, g.axis, {D, 1.5 * D, tip_z, annulus_top}, w);
    s.annulus_v_z_m_s = a.velocity_z();
    s.annulus_phi = a.packing_fraction();
  } else {
    s.annulus_v_z_m_s = s.annulus_phi = nan;
  }
  const double fast = v0 / 10.0, slow_hi = v0 / 80.0, moving = v0 / 320.0;
  const double far_r = g.far_field_radius_m > 0.0 ? g.far_field_radius_m : 2.0 * D;
  const double surface_layer_z = g.surface_z_m - 2.0 * d;
  double moving_momentum = 0.0, moving_count = 0.0;
  double far_surface_mass = 0.0, far_surface_momentum = 0.0;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const double m = grains.mass[i], vz = grains.motion[i].vz, vz_abs = std::abs(vz);
    const double speed = std::sqrt(grains.motion[i].vx * grains.motion[i].vx + grains.motion[i].vy * grains.motion[i].vy + vz * vz);
    const Vec3 off = domain.displacement(grains.position(i), {g.axis.x_m, g.axis.y_m, grains.z[i]});
    const double r = std::hypot(off.x, off.y);
    if (vz > moving) s.moving_mass_kg += m;
    if (speed > moving) s.moving_mass_speed_kg += m;
    if (r > far_r) {
      if (vz > moving) s.far_moving_mass_kg += m;
      if (grains.z[i] + grains.radius[i] >= surface_layer_z) {
        far_surface_mass += m;
        far_surface_momentum += m * vz;
      }
    }
    if (r <= 0.5 * D) continue;
    if (vz_abs > moving) {
      moving_momentum += m * vz_abs;
      moving_count += 1.0;
      if (vz_abs > fast) {
        s.fast_momentum_kg_m_s += m * vz_abs;
        s.fast_count += 1.0;
      } else if (vz_abs <= slow_hi) {
        s.slow_momentum_kg_m_s += m * vz_abs;
        s.slow_count += 1.0;
      }
    }
    if (speed > moving) {
      if (speed > fast) {
        s.fast_momentum_speed_kg_m_s += m * speed;
        s.fast_count_speed += 1.0;
      } else if (speed <= slow_hi) {
        s.slow_momentum_speed_kg_m_s += m * speed;
        s.slow_count_speed += 1.0;
      }
    }
  }
  s.mean_moving_momentum_kg_m_s = moving_count > 0.0 ? moving_momentum / moving_count : nan;
  s.far_surface_v_z_m_s = far_surface_mass > 0.0 ? far_surface_momentum / far_surface_mass : nan;
  return s;
}

}  // namespace intrude
