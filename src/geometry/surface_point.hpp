#pragma once
// What a body answers for a grain centre (geometry/body.hpp, geometry/triangle_mesh.hpp).
#include "core/vec3.hpp"

namespace intrude {

struct SurfacePoint {
  double distance;  // from the grain centre to the surface, along normal, m
  Vec3 normal;      // unit, from the surface towards the grain centre
  Vec3 point;       // closest surface point
};

}  // namespace intrude
