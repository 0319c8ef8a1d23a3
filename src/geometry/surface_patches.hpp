#pragma once
// The pieces of a body's surface a stress map sums over (protocol/stress_map.hpp): a plate's
// face cells (geometry/plate_patches.hpp) or a mesh's facets (geometry/mesh_patches.hpp).
#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include "core/vec3.hpp"

namespace intrude {

struct SurfacePatch {
  int face;                       // a plate's face 0..5; a mesh's facet
  Vec3 centre, normal;            // own frame; the normal points out of the body
  std::array<Vec3, 4> corners;    // own frame, counter-clockwise seen from outside
  double area_m2;
  int corner_count = 4;           // 3 for a mesh's facet
};

// The patches a stress map sums over, and which of them a contact (own frame: the point on the
// surface and the normal towards the grain) belongs to.
struct SurfacePatches {
  std::vector<SurfacePatch> patches;
  std::function<std::size_t(const Vec3& point, const Vec3& normal)> patch_of;
};

}  // namespace intrude
