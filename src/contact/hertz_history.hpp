#pragma once
// LAMMPS `pair gran/hertz/history`, term by term:
//   F_n = sqrt(delta R*) (k_n delta - m* gamma_n v_n) n
//   F_t = -sqrt(delta R*) (k_t xi + m* gamma_t v_t),  |F_t| <= mu |F_n|
// xi, the tangential spring, grows by v_t dt, is projected onto the current tangent plane each
// step, and is rescaled at the Coulomb limit so that the capped force is what the spring holds.
#include <cmath>

#include "contact/kinematics.hpp"

namespace intrude {

struct HertzHistoryLaw {
  struct History {
    Vec3 spring;  // xi, m

    bool active() const { return spring.x != 0.0 || spring.y != 0.0 || spring.z != 0.0; }
    History reversed() const { return {-spring}; }
  };

  double kn = 0.0;          // Pa
  double kt = 0.0;          // Pa
  double gamma_n = 0.0;     // 1/(s m)
  double gamma_t = 0.0;     // 1/(s m)
  double friction = 0.0;    // mu
  bool no_attraction = false;  // clip F_n at 0 (LAMMPS limit_damping)

  ContactForce evaluate(const ContactKinematics& c, double dt, History& h) const {
    const Vec3& n = c.normal;
    const double v_normal = dot(c.v_rel, n);
    const double hertz_factor = std::sqrt(c.overlap * c.r_eff);
    double normal = hertz_factor * (kn * c.overlap - c.m_eff * gamma_n * v_normal);
    if (no_attraction && normal < 0.0) normal = 0.0;

    const Vec3 slip = contact_slip_velocity(c, v_normal);
    Vec3 spring = h.spring + slip * dt;
    const double spring_length = norm(spring);
    spring -= n * dot(spring, n);

    const Vec3 damping = slip * (c.m_eff * gamma_t);
    Vec3 tangential = -hertz_factor * (spring * kt + damping);
    const double tangential_mag = norm(tangential);
    const double coulomb_limit = friction * std::fabs(normal);
    if (tangential_mag > coulomb_limit) {
      if (spring_length != 0.0 && kt > 0.0) {
        const double ratio = coulomb_limit / tangential_mag;
        spring = (spring + damping * (1.0 / kt)) * ratio - damping * (1.0 / kt);
        tangential *= ratio;
      } else {
        spring = Vec3{};
        tangential = Vec3{};
      }
    }
    h.spring = spring;
    return {n * normal + tangential, tangential, normal};
  }

  // Elastic energy stored in the contact (normal Hertz part plus the tangential spring), J.
  double stored_energy(const ContactKinematics& c, const History& h) const {
    const double hertz_factor = std::sqrt(c.overlap * c.r_eff);
    return 0.4 * kn * hertz_factor * c.overlap * c.overlap + 0.5 * kt * hertz_factor * norm2(h.spring);
  }
};

}  // namespace intrude
