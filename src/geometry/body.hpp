#pragma once
// Analytic solids the grains touch: fixed or moving walls and intruders. Each shape answers,
// for a grain centre, the signed distance to its surface (positive on the grains' side), the
// unit normal pointing from the surface towards the grain, and the closest surface point.
// Bodies move rigidly about `origin`: with a prescribed velocity and angular velocity, or, with
// a mass (BodyDynamics), as the grains, gravity and an applied force move them.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/vec3.hpp"
#include "geometry/surface_point.hpp"
#include "geometry/triangle_mesh.hpp"

namespace intrude {

enum class BodyShape {
  plane,            // origin on the plane, axis = unit normal towards the grains
  cylinder_inside,  // grains inside a cylinder: origin on the axis, axis = unit direction
  rod,              // solid flat-bottomed cylinder: origin = centre of the bottom disk,
                    // axis = unit direction from the bottom up; endless upwards
  sphere,           // solid sphere: origin = centre
  cone,             // solid cone: origin = tip, axis = unit direction from the tip into
                    // the cone; half_angle between axis and side; endless upwards
  plate,            // solid box: origin = centre, side_axis = its own x, axis = its own z
                    // (own y = axis x side_axis); half_size = half its length, width, thickness
  mesh,             // closed triangle mesh (geometry/triangle_mesh.hpp) in the frame of origin,
                    // side_axis, own y and axis
};


// A body that the grains move (mass_kg > 0): the engine integrates it with the grains' velocity
// Verlet from the grains' load, the applied force and gravity. The load of the last force
// evaluation is kept here, with the body, so that a checkpoint of the bodies carries it.
struct BodyDynamics {
  double mass_kg = 0.0;        // 0: the motion is prescribed (velocity and angular_velocity held)
  double inertia_kg_m2 = 0.0;  // about origin, the same about every axis (a sphere); 0: no rotation
  // 1: moves along z only, without rotation (a rod on a linear guide). A byte, not a bool: the
  // bodies are checkpointed as their bytes, and any byte read back must be a valid value.
  std::uint8_t guided = 1;
  Vec3 applied_force_N;        // besides gravity and the grains
  Vec3 grain_force_N, grain_torque_N_m;  // the grains' load at the last force evaluation

  bool free() const { return mass_kg > 0.0; }
};

struct Body {
  BodyShape shape = BodyShape::plane;
  Vec3 origin;
  Vec3 axis{0.0, 0.0, 1.0};
  double radius = 0.0;      // cylinder, rod or sphere radius, m
  double half_angle = 0.0;  // cone, rad
  Vec3 side_axis{1.0, 0.0, 0.0};  // plate: unit, its own x, perpendicular to axis
  Vec3 half_size;                 // plate: half its length (own x), width (own y), thickness (own z), m
  Vec3 velocity;          // m/s
  Vec3 angular_velocity;  // rad/s, about origin
  BodyDynamics dynamics;
  // mesh: its triangles, owned by the scenario (IntruderSpec::mesh), not by the body: a
  // checkpoint writes the bodies as bytes with this null, and whoever restores them attaches
  // the mesh again. Without one a mesh body touches nothing.
  const TriangleMesh* mesh = nullptr;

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

  static Body rod(const Vec3& bottom_centre, const Vec3& axis, double radius) {
    Body b = cylinder_inside(bottom_centre, axis, radius);
    b.shape = BodyShape::rod;
    return b;
  }
  static Body solid_sphere(const Vec3& centre, double radius) {
    Body b;
    b.shape = BodyShape::sphere;
    b.origin = centre;
    b.radius = radius;
    return b;
  }
  static Body cone(const Vec3& tip, const Vec3& axis, double half_angle) {
    Body b;
    b.shape = BodyShape::cone;
    b.origin = tip;
    b.axis = axis * (1.0 / norm(axis));
    b.half_angle = half_angle;
    return b;
  }

  // A box centred on `centre`, its own x along `own_x` and its own z along `own_z` (made
  // perpendicular to own_x), `size` its full length, width and thickness.
  static Body plate(const Vec3& centre, const Vec3& own_x, const Vec3& own_z, const Vec3& size) {
    Body b;
    b.shape = BodyShape::plate;
    b.origin = centre;
    b.side_axis = own_x * (1.0 / norm(own_x));
    const Vec3 z = own_z - b.side_axis * dot(own_z, b.side_axis);
    b.axis = z * (1.0 / norm(z));
    b.half_size = size * 0.5;
    return b;
  }
  Vec3 own_y() const { return cross(axis, side_axis); }
  // The farthest surface point from origin, for a body that turns (a plate's half diagonal; a
  // sphere's radius); infinite for the endless shapes, which turn about their own axis only.
  double reach_from_origin_m() const {
    switch (shape) {
      case BodyShape::plate: return norm(half_size);
      case BodyShape::sphere: return radius;
      case BodyShape::mesh: return mesh ? mesh->reach_m() : 0.0;
      default: return INFINITY;
    }
  }

  SurfacePoint closest(const Vec3& centre) const {
    switch (shape) {
      case BodyShape::plane: {
        const double d = dot(centre - origin, axis);
        return {d, axis, centre - axis * d};
      }
      case BodyShape::cylinder_inside: {
        const Axial a = axial(centre);
        return {radius - a.radial, -a.outward, centre + a.outward * (radius - a.radial)};
      }
      case BodyShape::rod: return closest_on_rod(centre);
      case BodyShape::sphere: {
        const Vec3 rel = centre - origin;
        const double r = norm(rel);
        const Vec3 outward = r > 0.0 ? rel * (1.0 / r) : axis;
        return {r - radius, outward, origin + outward * radius};
      }
      case BodyShape::cone: return closest_on_cone(centre);
      case BodyShape::plate: return closest_on_plate(centre);
      case BodyShape::mesh: return closest_on_mesh(centre);
    }
    return {INFINITY, axis, centre};
  }

  Vec3 surface_velocity(const Vec3& point) const { return velocity + cross(angular_velocity, point - origin); }

 private:
  // A point in the body's cylindrical frame: height along the axis from the origin, distance
  // from the axis, and the unit direction away from it (on the axis every direction is as
  // good; one that does not depend on the grain is picked).
  struct Axial {
    double height, radial;
    Vec3 outward;
  };
  Axial axial(const Vec3& centre) const {
    const Vec3 rel = centre - origin;
    const double height = dot(rel, axis);
    const Vec3 r = rel - axis * height;
    const double s = norm(r);
    return {height, s, s > 0.0 ? r * (1.0 / s) : perpendicular_to_axis()};
  }

  // Bottom disk, rim edge or side, whichever is nearest; inside the rod, the surface the
  // centre is least deep behind.
  SurfacePoint closest_on_rod(const Vec3& centre) const {
    const auto [height, s, outward] = axial(centre);
    const Vec3 rim_foot = origin + outward * radius;  // rim point in this grain's half-plane
    if (height <= 0.0) {
      if (s <= radius) return {-height, -axis, centre - axis * height};
      const Vec3 from_rim = centre - rim_foot;
      const double d = norm(from_rim);
      return {d, from_rim * (1.0 / d), rim_foot};
    }
    if (s >= radius || s - radius > -height) {
      return {s - radius, outward, centre - outward * (s - radius)};
    }
    return {-height, -axis, centre - axis * height};
  }

  // In the half-plane through the axis and the centre, the side is the line from the tip at
  // half_angle to the axis; beyond the tip (behind the side's normal) the tip is nearest.
  SurfacePoint closest_on_cone(const Vec3& centre) const {
    const auto [height, s, outward] = axial(centre);
    const double c = std::cos(half_angle), sn = std::sin(half_angle);
    const double along_side = s * sn + height * c;
    if (along_side <= 0.0) {
      const Vec3 rel = centre - origin;
      const double r = norm(rel);
      return {r, r > 0.0 ? rel * (1.0 / r) : -axis, origin};
    }
    const double d = s * c - height * sn;
    const Vec3 normal = outward * c - axis * sn;
    return {d, normal, centre - normal * d};
  }

  // In the plate's own frame: outside, the box point nearest the centre (a face, an edge or a
  // corner, by clamping each coordinate); inside, the face the centre is least deep behind.
  SurfacePoint closest_on_plate(const Vec3& centre) const {
    const Vec3 rel = centre - origin;
    const Vec3 e[3] = {side_axis, own_y(), axis};
    const double h[3] = {half_size.x, half_size.y, half_size.z};
    double local[3], clamped[3];
    bool outside = false;
    for (int k = 0; k < 3; ++k) {
      local[k] = dot(rel, e[k]);
      clamped[k] = std::clamp(local[k], -h[k], h[k]);
      outside |= clamped[k] != local[k];
    }
    if (outside) {
      const Vec3 point = origin + e[0] * clamped[0] + e[1] * clamped[1] + e[2] * clamped[2];
      const Vec3 from_box = centre - point;
      const double d = norm(from_box);
      return {d, from_box * (1.0 / d), point};
    }
    int face = 0;
    for (int k = 1; k < 3; ++k) {
      if (h[k] - std::fabs(local[k]) < h[face] - std::fabs(local[face])) face = k;
    }
    const double side = local[face] < 0.0 ? -1.0 : 1.0;
    const double depth = h[face] - std::fabs(local[face]);
    return {-depth, e[face] * side, centre + e[face] * (side * depth)};
  }

  // In the mesh's own frame, and back.
  SurfacePoint closest_on_mesh(const Vec3& centre) const {
    if (mesh == nullptr) return {INFINITY, axis, centre};
    const Vec3 rel = centre - origin, y = own_y();
    const SurfacePoint local = mesh->closest({dot(rel, side_axis), dot(rel, y), dot(rel, axis)});
    auto world = [&](const Vec3& v) { return side_axis * v.x + y * v.y + axis * v.z; };
    return {local.distance, world(local.normal), origin + world(local.point)};
  }

  Vec3 perpendicular_to_axis() const {
    const Vec3 trial = std::fabs(axis.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
    const Vec3 p = trial - axis * dot(trial, axis);
    return p * (1.0 / norm(p));
  }
};

}  // namespace intrude
