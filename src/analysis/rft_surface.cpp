#include "analysis/rft_surface.hpp"

#include <cmath>

namespace intrude {

std::optional<RftPatchFrame> rft_patch_frame(const Vec3& normal, const Vec3& velocity) {
  if (!(dot(normal, velocity) > 0.0)) return std::nullopt;
  const double speed = norm(velocity);
  const double horizontal = std::hypot(velocity.x, velocity.y), normal_horizontal = std::hypot(normal.x, normal.y);
  // The plane's horizontal direction e (the velocity's horizontal part points along +e).
  Vec3 e{1.0, 0.0, 0.0};
  if (horizontal > 1e-12 * speed) {
    e = {velocity.x / horizontal, velocity.y / horizontal, 0.0};
  } else if (normal_horizontal > 1e-12) {
    e = {normal.x / normal_horizontal, normal.y / normal_horizontal, 0.0};
  }
  const double n_e = dot(normal, e), n_z = normal.z;
  const double in_plane = std::hypot(n_e, n_z);
  if (in_plane == 0.0) return std::nullopt;
  // The plate whose leading face this is, in the scenario's sign with e as its x (attack > 0
  // turns its +e end down, its upward normal (sin, cos)); Li's beta is minus that, Li's x is -e.
  const double attack = n_z >= 0.0 ? std::atan2(n_e, n_z) : std::atan2(-n_e, -n_z);
  return RftPatchFrame{e, -attack, std::atan2(-velocity.z, dot(velocity, e)), in_plane};
}

Vec3 rft_patch_force(const RftCoefficients& c, const Vec3& normal, double area_m2, double depth_m, const Vec3& velocity) {
  if (!(depth_m > 0.0)) return {};
  const std::optional<RftPatchFrame> f = rft_patch_frame(normal, velocity);
  if (!f) return {};
  const RftAlpha a = rft_alpha(c, f->beta_rad, f->gamma_rad);
  const double scale = area_m2 * f->in_plane * depth_m;
  return Vec3{-a.x * f->e.x, -a.x * f->e.y, a.z} * scale;
}

std::optional<RftSample> rft_patch_sample(const Vec3& normal, double area_m2, double depth_m, const Vec3& velocity, const Vec3& force_N) {
  if (!(depth_m > 0.0) || !(area_m2 > 0.0)) return std::nullopt;
  const std::optional<RftPatchFrame> f = rft_patch_frame(normal, velocity);
  if (!f) return std::nullopt;
  const double projected = area_m2 * f->in_plane;
  return RftSample{f->beta_rad, f->gamma_rad, depth_m, -dot(force_N, f->e) / projected, force_N.z / projected};
}

RftLoad rft_surface_load(const RftCoefficients& c, std::span<const SurfacePatch> patches, const Vec3& origin, const Vec3& velocity,
                         const Vec3& angular_velocity) {
  RftLoad load;
  for (const SurfacePatch& p : patches) {
    const Vec3 at = origin + p.centre;
    const Vec3 f = rft_patch_force(c, p.normal, p.area_m2, -at.z, velocity + cross(angular_velocity, p.centre));
    load.force_N += f;
    load.torque_N_m += cross(p.centre, f);
  }
  return load;
}

}  // namespace intrude
