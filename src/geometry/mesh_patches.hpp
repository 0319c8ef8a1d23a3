#pragma once
// A mesh's facets as the patches of its stress map: a contact belongs to the facet it is
// nearest (TriangleMesh::closest_facet, the lowest of equally near ones on an edge).
#include <memory>

#include "geometry/surface_patches.hpp"
#include "geometry/triangle_mesh.hpp"

namespace intrude {

inline SurfacePatches mesh_patches(std::shared_ptr<const TriangleMesh> mesh) {
  SurfacePatches set;
  for (std::size_t k = 0; k < mesh->triangles().size(); ++k) {
    const auto& t = mesh->triangles()[k];
    const Vec3 a = mesh->vertices()[t[0]], b = mesh->vertices()[t[1]], c = mesh->vertices()[t[2]];
    const Vec3 n = cross(b - a, c - a);
    const double twice_area = norm(n);
    set.patches.push_back({static_cast<int>(k), (a + b + c) * (1.0 / 3.0), n * (1.0 / twice_area), {a, b, c, c}, 0.5 * twice_area, 3});
  }
  set.patch_of = [mesh](const Vec3& point, const Vec3&) { return mesh->closest_facet(point); };
  return set;
}

}  // namespace intrude
