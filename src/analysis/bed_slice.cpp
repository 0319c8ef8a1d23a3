#include "analysis/bed_slice.hpp"

#include <cmath>

namespace intrude {

std::vector<SliceGrain> bed_slice(const Particles& g, const Domain& domain, const Axis& axis, double surface_z) {
  std::vector<SliceGrain> slice;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec3 off = domain.displacement(g.position(i), {axis.x_m, axis.y_m, g.z[i]});
    if (std::abs(off.y) >= g.radius[i]) continue;
    slice.push_back({off.x, surface_z - g.z[i], std::sqrt(g.radius[i] * g.radius[i] - off.y * off.y),
                     std::sqrt(g.motion[i].vx * g.motion[i].vx + g.motion[i].vy * g.motion[i].vy + g.motion[i].vz * g.motion[i].vz)});
  }
  return slice;
}

}  // namespace intrude
