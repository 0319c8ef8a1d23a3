#pragma once
// The simulation box: its extent (for the cell grid) and which sides are periodic. Grains may
// leave a non-periodic extent; the cell grid clamps them into its edge cells.
#include <array>
#include <cmath>

#include "core/vec3.hpp"

namespace intrude {

struct Domain {
  Vec3 lo, hi;
  std::array<bool, 3> periodic{false, false, false};

  Vec3 length() const { return hi - lo; }

  // Minimum-image displacement a - b along the periodic axes.
  Vec3 displacement(const Vec3& a, const Vec3& b) const {
    Vec3 d = a - b;
    const Vec3 l = length();
    if (periodic[0]) d.x -= l.x * std::rint(d.x / l.x);
    if (periodic[1]) d.y -= l.y * std::rint(d.y / l.y);
    if (periodic[2]) d.z -= l.z * std::rint(d.z / l.z);
    return d;
  }
};

}  // namespace intrude
