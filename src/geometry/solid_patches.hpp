#pragma once
// The analytic intruders' surfaces cut into patches, for a resistive-force sum over them
// (analysis/rft_surface.hpp): the rod (bottom disk and side), the sphere, the cone. Own frame,
// the reference point at the origin as the engine places it (the rod's bottom centre, the
// sphere's centre, the cone's tip), the axis along +z. Each patch's area is its exact area and
// its centre's height the exact area-weighted mean height of the patch, so that a patch wholly
// below the surface carries the exact integral of the depth over it (a resistive law is linear in
// depth); its normal is the one at the patch's middle.
#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/surface_patches.hpp"

namespace intrude {

namespace solid_patches_detail {

inline Vec3 radial(double phi) { return {std::cos(phi), std::sin(phi), 0.0}; }

// An axisymmetric band between heights z1 < z2 at radii r1, r2, cut into `sectors` patches.
inline void add_band(std::vector<SurfacePatch>& out, int face, double z1, double r1, double z2, double r2, double mean_z,
                     double band_area, const Vec3& normal_at_zero, int sectors) {
  const double dphi = 2.0 * M_PI / sectors;
  for (int k = 0; k < sectors; ++k) {
    const double phi0 = k * dphi, phi = (k + 0.5) * dphi, phi1 = (k + 1) * dphi;
    const Vec3 u = radial(phi);
    const Vec3 n{normal_at_zero.x * u.x, normal_at_zero.x * u.y, normal_at_zero.z};
    const double mean_r = 0.5 * (r1 + r2);
    SurfacePatch p{face, Vec3{mean_r * u.x, mean_r * u.y, mean_z}, n,
                   {radial(phi0) * r1 + Vec3{0, 0, z1}, radial(phi1) * r1 + Vec3{0, 0, z1},
                    radial(phi1) * r2 + Vec3{0, 0, z2}, radial(phi0) * r2 + Vec3{0, 0, z2}},
                   band_area / sectors, 4};
    out.push_back(p);
  }
}

}  // namespace solid_patches_detail

// A flat-bottomed rod of radius r: the bottom disk in `rings` annuli (face 0) and the side from
// the bottom up to `height` in `bands` bands (face 1), each cut into `sectors`.
inline std::vector<SurfacePatch> rod_patches(double radius_m, double height_m, int rings, int bands, int sectors) {
  std::vector<SurfacePatch> out;
  for (int i = 0; i < rings; ++i) {
    const double r1 = radius_m * i / rings, r2 = radius_m * (i + 1) / rings;
    solid_patches_detail::add_band(out, 0, 0.0, r1, 0.0, r2, 0.0, M_PI * (r2 * r2 - r1 * r1), {0.0, 0.0, -1.0}, sectors);
  }
  for (int i = 0; i < bands; ++i) {
    const double z1 = height_m * i / bands, z2 = height_m * (i + 1) / bands;
    solid_patches_detail::add_band(out, 1, z1, radius_m, z2, radius_m, 0.5 * (z1 + z2), 2.0 * M_PI * radius_m * (z2 - z1),
                                   {1.0, 0.0, 0.0}, sectors);
  }
  return out;
}

// A sphere of radius r in `bands` zones of equal polar angle from the bottom pole, each cut into
// `sectors`. A zone's area is 2 pi r times its height, so its mean height is its middle.
inline std::vector<SurfacePatch> sphere_patches(double radius_m, int bands, int sectors) {
  std::vector<SurfacePatch> out;
  for (int i = 0; i < bands; ++i) {
    const double t1 = M_PI * i / bands, t2 = M_PI * (i + 1) / bands, t = 0.5 * (t1 + t2);
    const double z1 = -radius_m * std::cos(t1), z2 = -radius_m * std::cos(t2);
    solid_patches_detail::add_band(out, 0, z1, radius_m * std::sin(t1), z2, radius_m * std::sin(t2), 0.5 * (z1 + z2),
                                   2.0 * M_PI * radius_m * (z2 - z1), {std::sin(t), 0.0, -std::cos(t)}, sectors);
  }
  return out;
}

// A cone, tip down at the origin, of half-angle a, up to `height`, in `bands` bands of equal
// height, each cut into `sectors`. A band's area density grows with the radius, so with z: its
// mean height is (2/3)(z2^3 - z1^3)/(z2^2 - z1^2).
inline std::vector<SurfacePatch> cone_patches(double half_angle_rad, double height_m, int bands, int sectors) {
  std::vector<SurfacePatch> out;
  const double tan_a = std::tan(half_angle_rad);
  for (int i = 0; i < bands; ++i) {
    const double z1 = height_m * i / bands, z2 = height_m * (i + 1) / bands;
    const double mean_z = (2.0 / 3.0) * (z2 * z2 * z2 - z1 * z1 * z1) / (z2 * z2 - z1 * z1);
    const double area = M_PI * tan_a * (z2 * z2 - z1 * z1) / std::cos(half_angle_rad);
    solid_patches_detail::add_band(out, 0, z1, z1 * tan_a, z2, z2 * tan_a, mean_z, area,
                                   {std::cos(half_angle_rad), 0.0, -std::sin(half_angle_rad)}, sectors);
  }
  return out;
}

// The same cuts as a stress map's patches (protocol/stress_map.hpp), each about `patch_m` on a
// side, and which patch a contact belongs to (own frame: the point on the surface and the normal
// towards the grain). A rod's contact belongs to the bottom if its normal points down more than
// sideways (a rim contact to one face, not two), and to the side otherwise; the side's top band
// takes every contact above it (the rod is endless; `height_m` is cut past the deepest it goes).
// A sphere's contact belongs to the zone and sector of its normal.
namespace solid_patches_detail {

inline int count_for(double length_m, double patch_m, int at_least) {
  return std::max(at_least, static_cast<int>(std::lround(length_m / patch_m)));
}

inline int sector_of(double x, double y, int sectors) {
  const double phi = std::atan2(y, x);
  const int k = static_cast<int>(std::floor((phi < 0.0 ? phi + 2.0 * M_PI : phi) / (2.0 * M_PI) * sectors));
  return std::clamp(k, 0, sectors - 1);
}

}  // namespace solid_patches_detail

inline SurfacePatches rod_stress_patches(double radius_m, double height_m, double patch_m) {
  using namespace solid_patches_detail;
  const int rings = count_for(radius_m, patch_m, 1), sectors = count_for(2.0 * M_PI * radius_m, patch_m, 4),
            bands = count_for(height_m, patch_m, 1);
  SurfacePatches set;
  set.patches = rod_patches(radius_m, height_m, rings, bands, sectors);
  set.patch_of = [=](const Vec3& point, const Vec3& normal) -> std::size_t {
    const int sector = sector_of(point.x, point.y, sectors);
    if (-normal.z > std::hypot(normal.x, normal.y)) {
      const int ring = std::clamp(static_cast<int>(std::hypot(point.x, point.y) / radius_m * rings), 0, rings - 1);
      return static_cast<std::size_t>(ring * sectors + sector);
    }
    const int band = std::clamp(static_cast<int>(std::floor(point.z / height_m * bands)), 0, bands - 1);
    return static_cast<std::size_t>((rings + band) * sectors + sector);
  };
  return set;
}

inline SurfacePatches sphere_stress_patches(double radius_m, double patch_m) {
  using namespace solid_patches_detail;
  const int bands = count_for(M_PI * radius_m, patch_m, 2), sectors = count_for(2.0 * M_PI * radius_m, patch_m, 4);
  SurfacePatches set;
  set.patches = sphere_patches(radius_m, bands, sectors);
  set.patch_of = [=](const Vec3&, const Vec3& normal) -> std::size_t {
    const double polar = std::acos(std::clamp(-normal.z / norm(normal), -1.0, 1.0));  // 0 at the bottom pole
    const int band = std::clamp(static_cast<int>(polar / M_PI * bands), 0, bands - 1);
    return static_cast<std::size_t>(band * sectors + sector_of(normal.x, normal.y, sectors));
  };
  return set;
}

}  // namespace intrude
