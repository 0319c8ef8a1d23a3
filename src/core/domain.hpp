#pragma once
// The simulation box: its extent (for the cell grid) and which sides are periodic. Grains may
// leave a non-periodic extent; the cell grid clamps them into its edge cells.
#include <array>
#include <cmath>

#include "core/vec3.hpp"

namespace intrude {

// The minimum-image correction, without branches: the box's length and its inverse along each
// axis, both 0 along a bounded axis, where the correction then vanishes. This is the one place
// the correction is written; the AVX-512 screen (engine/screen_pairs.hpp) applies the same two
// operations lane by lane. The separations it corrects are less than a box long, so the
// rounded multiple is -1, 0 or 1 and the fused and unfused forms give the same bits.
struct MinimumImage {
  double lx = 0.0, ly = 0.0, lz = 0.0;
  double inv_lx = 0.0, inv_ly = 0.0, inv_lz = 0.0;

  static double along(double d, double length, double inv_length) {
    return std::fma(-length, std::rint(d * inv_length), d);
  }
  Vec3 operator()(const Vec3& d) const { return {along(d.x, lx, inv_lx), along(d.y, ly, inv_ly), along(d.z, lz, inv_lz)}; }
};

struct Domain {
  Vec3 lo, hi;
  std::array<bool, 3> periodic{false, false, false};

  Vec3 length() const { return hi - lo; }

  MinimumImage minimum_image() const {
    const Vec3 l = length();
    MinimumImage m;
    if (periodic[0]) m.lx = l.x, m.inv_lx = 1.0 / l.x;
    if (periodic[1]) m.ly = l.y, m.inv_ly = 1.0 / l.y;
    if (periodic[2]) m.lz = l.z, m.inv_lz = 1.0 / l.z;
    return m;
  }

  // Minimum-image displacement a - b along the periodic axes.
  Vec3 displacement(const Vec3& a, const Vec3& b) const { return minimum_image()(a - b); }
};

}  // namespace intrude
