#pragma once
// The grains cut by the vertical plane through an axis (the plane y = axis y), as circles in
// that plane: the paper's rendering of the bed (Fig. 1b).
#include <vector>

#include "analysis/coarse_grain.hpp"

namespace intrude {

struct SliceGrain {
  double x_m;               // along the plane, from the axis
  double depth_m;           // below the surface
  double section_radius_m;  // radius of the grain's circle in the plane
  double speed_m_s;
};

std::vector<SliceGrain> bed_slice(const Particles& grains, const Domain& domain, const Axis& axis, double surface_z_m);

}  // namespace intrude
