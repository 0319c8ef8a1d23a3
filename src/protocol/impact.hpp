#pragma once
// The two-body impact experiment: one or two spheres, optionally a fixed plane, no gravity.
// Measures the primary contact (sphere-sphere when there are two spheres, else sphere-plane):
// its duration (time with overlap > 0, crossings interpolated linearly between steps), its
// largest overlap and normal force, and the restitution of the relative velocity at the
// centres along and across the normal at first touch.
#include <cstdint>
#include <optional>
#include <vector>

#include "io/impact_spec.hpp"

namespace intrude {

struct ImpactSphereResult {
  Vec3 velocity, angular_velocity;
};

struct ImpactResult {
  double contact_duration_s = 0.0;
  double max_overlap_m = 0.0;
  double max_normal_force_N = 0.0;
  std::optional<double> normal_restitution;
  std::optional<double> tangential_restitution;
  std::vector<ImpactSphereResult> spheres;
  double timestep_s = 0.0;
  double contact_time_estimate_s = 0.0;  // undamped Hertz t_c at the approach speed
  std::uint64_t steps = 0;
};

// Throws InputError for a spec that cannot run (time step above t_c/10, bodies that never meet).
ImpactResult run_impact(const ImpactSpec& spec);

}  // namespace intrude
