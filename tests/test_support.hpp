#pragma once
// Helpers shared by the tests: reading the verification data and building impact specs.
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/impact_spec.hpp"

namespace intrude::test {

inline nlohmann::json load_verification(const std::string& name) {
  std::ifstream in(std::string(INTRUDE_TEST_DATA_DIR) + "/" + name);
  return nlohmann::json::parse(in);
}

// A sphere of the given material moving with `velocity`, its centre at `position`.
inline ImpactSphereSpec sphere(double radius, double density, double young, double poisson, Vec3 position,
                               Vec3 velocity, Vec3 spin = {}) {
  ImpactSphereSpec s;
  s.radius = radius;
  s.density = density;
  s.material = Material{young, poisson};
  s.position = position;
  s.velocity = velocity;
  s.angular_velocity = spin;
  return s;
}

inline ImpactContactSpec mindlin(double restitution, double friction) {
  ImpactContactSpec c;
  c.law = ContactLawKind::hertz_mindlin;
  c.restitution = restitution;
  c.friction = friction;
  c.tangential_damping_ratio = 0.0;
  return c;
}

inline ImpactContactSpec hertz_history(double kn, double gamma_n, double friction, bool no_attraction = false) {
  ImpactContactSpec c;
  c.law = ContactLawKind::hertz_history;
  c.kn = kn;
  c.kt = 2.0 / 7.0 * kn;
  c.gamma_n = gamma_n;
  c.gamma_t = 0.5 * gamma_n;
  c.friction = friction;
  c.no_attraction = no_attraction;
  return c;
}

inline ImpactPlaneSpec rigid_floor() { return ImpactPlaneSpec{}; }

}  // namespace intrude::test
