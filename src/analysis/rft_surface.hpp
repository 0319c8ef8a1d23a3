#pragma once
// Resistive-force theory on any surface: the map of analysis/rft_fit.hpp applied patch by patch
// to a body's surface (a mesh's facets, the analytic shapes' patches of
// geometry/solid_patches.hpp), as Li, Zhang & Goldman sum it over a leg (docs/rft.md,
// "Any shape"). Only a leading patch (its outward normal along its velocity, n . u > 0) feels
// the grains. Its plane of motion is the vertical plane through its velocity's horizontal part
// (through its normal's for a vertical velocity; the x-z plane for a horizontal patch moving
// vertically). In that plane it is the leading face of a plate at Li's angles (beta, gamma),
// and it feels that plate's stress, over its area projected on the plane: A |n_p|, with n_p its
// normal's part in the plane (a side patch of a rod dragged sideways counts with its frontal
// width).
#include <optional>
#include <span>

#include "analysis/rft_fit.hpp"
#include "core/vec3.hpp"
#include "geometry/surface_patches.hpp"

namespace intrude {

// A leading patch's plane of motion and angles: e its horizontal direction, Li's beta and gamma,
// and |n_p|, the part of the normal in the plane (its area counts that much). None for a patch
// that does not lead (n . u <= 0) or whose normal lies across the plane.
struct RftPatchFrame {
  Vec3 e;
  double beta_rad, gamma_rad, in_plane;
};
std::optional<RftPatchFrame> rft_patch_frame(const Vec3& normal, const Vec3& velocity);

// The map's force on one patch of outward unit normal n and area A at depth (> 0 below the
// surface; 0 above it), moving with velocity u.
Vec3 rft_patch_force(const RftCoefficients& c, const Vec3& normal, double area_m2, double depth_m, const Vec3& velocity);

// The inverse, for a fit from a stress map (intrude fit --rft --local): the grains' mean force
// on a patch as the sample of the map it measures, in Li's angles, over the projected area A |n_p|
// (sigma_x along Li's x = -e, sigma_z up). None where the patch does not lead or is not buried.
std::optional<RftSample> rft_patch_sample(const Vec3& normal, double area_m2, double depth_m, const Vec3& velocity, const Vec3& force_N);

struct RftLoad {
  Vec3 force_N, torque_N_m;  // the torque about the reference point
};

// The sum over the patches (own frame, not turned: the body's axes are the world's), the
// reference point at `origin` (the free surface at z = 0), moving with velocity v and angular
// velocity w (a patch at r from the reference point moves with v + w x r).
RftLoad rft_surface_load(const RftCoefficients& c, std::span<const SurfacePatch> patches, const Vec3& origin, const Vec3& velocity,
                         const Vec3& angular_velocity);

}  // namespace intrude
