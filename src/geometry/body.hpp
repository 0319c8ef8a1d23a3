#pragma once
// Analytic solids the grains touch: fixed or moving walls and intruders. Each shape answers,
// for a grain centre, the signed distance to its surface (positive on the grains' side), the
// unit normal pointing from the surface towards the grain, and the closest surface point.
// Bodies move rigidly with a prescribed velocity and angular velocity about `origin`.
#include <cmath>

#include "core/vec3.hpp"

namespace intrude {

enum class BodyShape {
  plane,            // origin on the plane, axis = unit normal towards the grains
  cylinder_inside,  // grains inside a cylinder: origin on the axis, axis = unit direction
};

struct SurfacePoint {
  double distance;  // from the grain centre to the surface, along normal, m
  Vec3 normal;      // unit, from the surface towards the grain centre
  Vec3 point;       // closest surface point
};

struct Body {
  BodyShape shape = BodyShape::plane;
  Vec3 origin;
  Vec3 axis{0.0, 0.0, 1.0};
  double radius = 0.0;  // cylinder radius, m
  Vec3 velocity;          // m/s
  Vec3 angular_velocity;  // rad/s, about origin

  static Body plane(const Vec3& point, const Vec3& normal) {
    Body b;
    b.shape = BodyShape::plane;
    b.origin = point;
    b.axis = normal * (1.0 / norm(normal));
    return b;
  }
  static Body cylinder_inside(const Vec3& axis_point, const Vec3& axis, double radius) {
    Body b;
    b.shape = BodyShape::cylinder_inside;
    b.origin = axis_point;
    b.axis = axis * (1.0 / norm(axis));
    b.radius = radius;
    return b;
  }

  SurfacePoint closest(const Vec3& centre) const {
    switch (shape) {
      case BodyShape::plane: {
        const double d = dot(centre - origin, axis);
        return {d, axis, centre - axis * d};
      }
      case BodyShape::cylinder_inside: {
        const Vec3 rel = centre - origin;
        const Vec3 radial = rel - axis * dot(rel, axis);
        const double s = norm(radial);
        // On the axis every direction is closest; pick one that does not depend on the grain.
        const Vec3 outward = s > 0.0 ? radial * (1.0 / s) : perpendicular_to_axis();
        return {radius - s, -outward, centre + outward * (radius - s)};
      }
    }
    return {INFINITY, axis, centre};
  }

  Vec3 surface_velocity(const Vec3& point) const { return velocity + cross(angular_velocity, point - origin); }

 private:
  Vec3 perpendicular_to_axis() const {
    const Vec3 trial = std::fabs(axis.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
    const Vec3 p = trial - axis * dot(trial, axis);
    return p * (1.0 / norm(p));
  }
};

}  // namespace intrude
