#pragma once
// An intruder's surface as triangles, for viewing beside the grains (ParaView): a rod up to a
// height above its bottom, a sphere, a cone up to a height above its tip, `segments` around the
// axis; a plate's six faces. Walls and containers have no mesh (an empty one).
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "geometry/body.hpp"

namespace intrude {

struct SurfaceMesh {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

inline SurfaceMesh body_mesh(const Body& b, double height_m, int segments = 48) {
  SurfaceMesh m;
  if (b.shape == BodyShape::mesh) {
    if (b.mesh == nullptr) return m;
    const Vec3 y = b.own_y();
    for (const Vec3& v : b.mesh->vertices()) m.points.push_back(b.origin + b.side_axis * v.x + y * v.y + b.axis * v.z);
    m.triangles = b.mesh->triangles();
    return m;
  }
  // Two unit vectors across the axis.
  const Vec3 a = b.axis;
  const Vec3 helper = std::fabs(a.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  Vec3 u = cross(a, helper);
  u = u * (1.0 / norm(u));
  const Vec3 v = cross(a, u);
  auto ring = [&](const Vec3& centre, double r) {
    const auto first = static_cast<std::uint32_t>(m.points.size());
    for (int k = 0; k < segments; ++k) {
      const double phi = 2.0 * M_PI * k / segments;
      m.points.push_back(centre + u * (r * std::cos(phi)) + v * (r * std::sin(phi)));
    }
    return first;
  };
  auto band = [&](std::uint32_t lower, std::uint32_t upper) {
    for (int k = 0; k < segments; ++k) {
      const auto k1 = static_cast<std::uint32_t>((k + 1) % segments), k0 = static_cast<std::uint32_t>(k);
      m.triangles.push_back({lower + k0, lower + k1, upper + k1});
      m.triangles.push_back({lower + k0, upper + k1, upper + k0});
    }
  };
  auto cap = [&](const Vec3& centre, std::uint32_t ring_start, bool down) {
    const auto c = static_cast<std::uint32_t>(m.points.size());
    m.points.push_back(centre);
    for (int k = 0; k < segments; ++k) {
      const auto k1 = static_cast<std::uint32_t>((k + 1) % segments), k0 = static_cast<std::uint32_t>(k);
      if (down) m.triangles.push_back({c, ring_start + k1, ring_start + k0});
      else m.triangles.push_back({c, ring_start + k0, ring_start + k1});
    }
  };
  switch (b.shape) {
    case BodyShape::rod: {
      const std::uint32_t bottom = ring(b.origin, b.radius), top = ring(b.origin + a * height_m, b.radius);
      band(bottom, top);
      cap(b.origin, bottom, true);
      cap(b.origin + a * height_m, top, false);
      break;
    }
    case BodyShape::cone: {
      const double r_top = height_m * std::tan(b.half_angle);
      const std::uint32_t top = ring(b.origin + a * height_m, r_top);
      cap(b.origin, top, false);
      cap(b.origin + a * height_m, top, false);
      break;
    }
    case BodyShape::sphere: {
      const int rings = segments / 2;
      std::uint32_t previous = 0;
      for (int j = 1; j < rings; ++j) {
        const double theta = M_PI * j / rings;
        const std::uint32_t r = ring(b.origin - a * (b.radius * std::cos(theta)), b.radius * std::sin(theta));
        if (j == 1) cap(b.origin - a * b.radius, r, true);
        else band(previous, r);
        previous = r;
      }
      cap(b.origin + a * b.radius, previous, false);
      break;
    }
    case BodyShape::plate: {
      // Corner k has its own x, y, z at the + side where bit 0, 1, 2 of k is set.
      const Vec3 e[3] = {b.side_axis * b.half_size.x, b.own_y() * b.half_size.y, b.axis * b.half_size.z};
      for (std::uint32_t k = 0; k < 8; ++k) {
        m.points.push_back(b.origin + e[0] * ((k & 1) ? 1.0 : -1.0) + e[1] * ((k & 2) ? 1.0 : -1.0) +
                           e[2] * ((k & 4) ? 1.0 : -1.0));
      }
      // Two triangles per face, counter-clockwise seen from outside.
      const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& f : faces) {
        m.triangles.push_back({f[0], f[1], f[2]});
        m.triangles.push_back({f[0], f[2], f[3]});
      }
      break;
    }
    case BodyShape::plane:
    case BodyShape::cylinder_inside:
    case BodyShape::mesh: break;
  }
  return m;
}

}  // namespace intrude
