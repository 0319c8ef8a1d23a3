#pragma once
// A body's orientation as a unit quaternion (w, x, y, z), the form LIGGGHTS and ParaView read:
// the rotation that takes the world's x and z axes to the body's own (Body::side_axis,
// Body::axis). Shepperd's method: the largest of the four squares is taken first, so the
// result is accurate for every rotation. Sign: w >= 0.
#include <cmath>

#include "core/vec3.hpp"

namespace intrude {

struct Quaternion {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

inline Quaternion orientation_quaternion(const Vec3& own_x, const Vec3& own_z) {
  const Vec3 own_y = cross(own_z, own_x);
  // The rotation matrix's columns are the body's axes: m[row][column].
  const double m00 = own_x.x, m10 = own_x.y, m20 = own_x.z;
  const double m01 = own_y.x, m11 = own_y.y, m21 = own_y.z;
  const double m02 = own_z.x, m12 = own_z.y, m22 = own_z.z;
  const double trace = m00 + m11 + m22;
  Quaternion q;
  if (trace >= m00 && trace >= m11 && trace >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    q = {0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s};
  } else if (m00 >= m11 && m00 >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + m00 - m11 - m22);
    q = {(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s};
  } else if (m11 >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + m11 - m00 - m22);
    q = {(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m22 - m00 - m11);
    q = {(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s};
  }
  if (q.w < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
  return q;
}

}  // namespace intrude
