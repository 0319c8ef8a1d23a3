#pragma once
// The two-body impact experiment's input (CONTRACTS.md, "Impact experiment"), parsed strictly.
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/material.hpp"
#include "core/vec3.hpp"

namespace intrude {

enum class ContactLawKind { hertz_history, hertz_mindlin };

struct ImpactContactSpec {
  ContactLawKind law = ContactLawKind::hertz_mindlin;
  double friction = 0.0;
  bool no_attraction = false;
  // hertz-mindlin
  double restitution = 1.0;
  double tangential_damping_ratio = 0.5;
  // hertz-history
  double kn = 0.0, kt = 0.0, gamma_n = 0.0, gamma_t = 0.0;
};

struct ImpactSphereSpec {
  double radius = 0.0;   // m
  double density = 0.0;  // kg/m^3
  std::optional<Material> material;
  Vec3 position, velocity, angular_velocity;
};

struct ImpactPlaneSpec {
  Vec3 point;
  Vec3 normal{0.0, 0.0, 1.0};
  std::optional<Material> material;  // rigid when absent
};

struct ImpactSpec {
  std::optional<double> timestep_s;
  std::optional<double> duration_s;
  ImpactContactSpec contact;
  std::vector<ImpactSphereSpec> spheres;
  std::optional<ImpactPlaneSpec> plane;
};

// Throws InputError naming the key for anything malformed or out of range.
ImpactSpec parse_impact_spec(const toml::table& table);

}  // namespace intrude
