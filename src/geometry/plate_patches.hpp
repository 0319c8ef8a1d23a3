#pragma once
// A plate's six faces cut into patches about `patch_size` on a side, for the stress map of its
// surface (protocol/stress_map.hpp). Everything is in the plate's own frame (own x, y, z =
// Body::side_axis, own_y(), axis): faces 0..5 are +x, -x, +y, -y, +z, -z; on each face u and v
// run along the next two axes in order (x: y, z; y: x, z; z: x, y).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/surface_patches.hpp"

namespace intrude {

class PlatePatches {
 public:
  PlatePatches(const Vec3& half_size, double patch_size) : h_{half_size.x, half_size.y, half_size.z} {
    for (int face = 0; face < 6; ++face) {
      constexpr int kU[3] = {1, 0, 0}, kV[3] = {2, 2, 1};  // the in-plane axes of the faces normal to x, y, z
      const int k = face / 2, u = kU[k], v = kV[k];
      axes_[face] = {k, u, v};
      n_[face][0] = std::max(1, static_cast<int>(std::lround(2.0 * h_[u] / patch_size)));
      n_[face][1] = std::max(1, static_cast<int>(std::lround(2.0 * h_[v] / patch_size)));
      first_[face] = patches_.size();
      const double sign = face % 2 == 0 ? 1.0 : -1.0;
      const double du = 2.0 * h_[u] / n_[face][0], dv = 2.0 * h_[v] / n_[face][1];
      for (int j = 0; j < n_[face][1]; ++j) {
        for (int i = 0; i < n_[face][0]; ++i) {
          auto at = [&](double a, double b) {
            double c[3];
            c[k] = sign * h_[k];
            c[u] = -h_[u] + a * du;
            c[v] = -h_[v] + b * dv;
            return Vec3{c[0], c[1], c[2]};
          };
          double n[3] = {0.0, 0.0, 0.0};
          n[k] = sign;
          std::array<Vec3, 4> corners{at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
          // Counter-clockwise seen from outside: (u, v, n) is right-handed on some faces only.
          const Vec3 normal{n[0], n[1], n[2]};
          if (dot(cross(corners[1] - corners[0], corners[3] - corners[0]), normal) < 0.0) std::swap(corners[1], corners[3]);
          patches_.push_back({face, at(i + 0.5, j + 0.5), normal, corners, du * dv});
        }
      }
    }
  }

  const std::vector<SurfacePatch>& patches() const { return patches_; }
  SurfacePatches as_set() const {
    return {patches_, [copy = *this](const Vec3& point, const Vec3& normal) { return copy.patch_of(point, normal); }};
  }

  // The patch of a contact at `point` (own frame, on the surface) whose normal (own frame,
  // towards the grain) is `normal`: the face the normal points out of most (on an edge or a
  // corner the contact belongs to one face only), then the cell of the point's two in-plane
  // coordinates.
  std::size_t patch_of(const Vec3& point, const Vec3& normal) const {
    const double n[3] = {normal.x, normal.y, normal.z}, p[3] = {point.x, point.y, point.z};
    int k = 0;
    for (int a = 1; a < 3; ++a) {
      if (std::fabs(n[a]) > std::fabs(n[k])) k = a;
    }
    const int face = 2 * k + (n[k] < 0.0 ? 1 : 0);
    const auto [axis, u, v] = axes_[face];
    auto cell = [&](int along, int count) {
      const int c = static_cast<int>(std::floor((p[along] + h_[along]) / (2.0 * h_[along]) * count));
      return std::clamp(c, 0, count - 1);
    };
    return first_[face] + static_cast<std::size_t>(cell(v, n_[face][1]) * n_[face][0] + cell(u, n_[face][0]));
  }

 private:
  double h_[3];
  std::array<std::array<int, 3>, 6> axes_{};
  int n_[6][2] = {};
  std::size_t first_[6] = {};
  std::vector<SurfacePatch> patches_;
};

}  // namespace intrude
