#pragma once
// Hertz-Mindlin from material constants:
//   F_n = k_n sqrt(R*) delta^(3/2) - eta_n v_n,   k_n = 4/3 E*,
//   eta_n = alpha(e) sqrt(m* F_ne / delta),  alpha(e) = sqrt(5) (-ln e) / sqrt(pi^2 + ln^2 e)
// (this dashpot makes the restitution independent of speed and exactly e without clipping).
// Tangential: incremental Mindlin-Deresiewicz no-slip stiffness, dF_t = -8 G* a v_t dt with
// a = sqrt(R* delta); the stored force is rotated into the current tangent plane each step,
// scaled by a/a_prev while the contact unloads (so the spring gives back no more energy than
// it stored), and capped by Coulomb. An optional tangential dashpot eta_t = ratio * eta_n.
#include <cmath>

#include "contact/kinematics.hpp"

namespace intrude {

struct HertzMindlinLaw {
  struct History {
    Vec3 elastic_force;        // stored tangential force, N
    double contact_radius = 0.0;  // a at the previous step, m

    bool active() const { return contact_radius != 0.0; }
    History reversed() const { return {-elastic_force, contact_radius}; }
  };
  using StoredHistory = History;  // kept in double precision between steps

  double kn = 0.0;               // 4/3 E*, Pa
  double shear_stiffness = 0.0;  // 8 G*, Pa
  double damping_alpha = 0.0;    // alpha(e), dimensionless
  double tangential_damping_ratio = 0.0;  // eta_t / eta_n
  double friction = 0.0;
  bool no_attraction = false;

  ContactForce evaluate(const ContactKinematics& c, double dt, History& h) const {
    const Vec3& n = c.normal;
    const double v_normal = dot(c.v_rel, n);
    const double a = std::sqrt(c.overlap * c.r_eff);
    const double eta_n = damping_alpha * std::sqrt(c.m_eff * kn * a);
    double normal = kn * a * c.overlap - eta_n * v_normal;
    if (no_attraction && normal < 0.0) normal = 0.0;

    const Vec3 slip = contact_slip_velocity(c, v_normal);
    Vec3 elastic = h.elastic_force;
    const double stored_mag = norm(elastic);
    if (stored_mag > 0.0) {
      elastic -= n * dot(elastic, n);
      const double in_plane_mag = norm(elastic);
      double scale = in_plane_mag > 0.0 ? stored_mag / in_plane_mag : 0.0;
      if (a < h.contact_radius) scale *= a / h.contact_radius;
      elastic *= scale;
    }
    elastic -= slip * (shear_stiffness * a * dt);

    const Vec3 damping = slip * (tangential_damping_ratio * eta_n);
    Vec3 tangential = elastic - damping;
    const double tangential_mag = norm(tangential);
    const double coulomb_limit = friction * std::fabs(normal);
    if (tangential_mag > coulomb_limit) {
      tangential *= coulomb_limit / tangential_mag;
      elastic = tangential + damping;
    }
    h.elastic_force = elastic;
    h.contact_radius = a;
    return {n * normal + tangential, tangential, normal};
  }

  double stored_energy(const ContactKinematics& c, const History& h) const {
    const double a = std::sqrt(c.overlap * c.r_eff);
    const double tangential = a > 0.0 ? 0.5 * norm2(h.elastic_force) / (shear_stiffness * a) : 0.0;
    return 0.4 * kn * a * c.overlap * c.overlap + tangential;
  }
};

}  // namespace intrude
