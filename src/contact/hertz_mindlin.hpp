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
#include "contact/law_parts.hpp"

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
    return evaluate_by_components(*this, c, dt, h);
  }

  // The per-pair evaluator on plain numbers, as HertzHistoryLaw's (contact/pair_batch.hpp).
  void evaluate_components(double nx, double ny, double nz, double overlap, double vx, double vy, double vz,
                           double sx, double sy, double sz, double r_eff, double m_eff, double dt, History& h,
                           double& fx, double& fy, double& fz, double& ftx, double& fty, double& ftz,
                           double& normal_out) const {
    const double v_normal = vx * nx + vy * ny + vz * nz;
    const double a = hertz_contact_radius(overlap, r_eff);
    const double eta_n = damping_alpha * std::sqrt(m_eff * kn * a);
    const double normal = clip_attraction(kn * a * overlap - eta_n * v_normal, no_attraction);
    double slip_x, slip_y, slip_z;
    slip_velocity(nx, ny, nz, v_normal, vx, vy, vz, sx, sy, sz, slip_x, slip_y, slip_z);

    // The stored force rotated into the tangent plane at its own magnitude, shrunk with a.
    double e_x = h.elastic_force.x, e_y = h.elastic_force.y, e_z = h.elastic_force.z;
    const double stored_mag = std::sqrt(e_x * e_x + e_y * e_y + e_z * e_z);
    if (stored_mag > 0.0) {
      const double e_n = e_x * nx + e_y * ny + e_z * nz;
      e_x -= nx * e_n; e_y -= ny * e_n; e_z -= nz * e_n;
      const double in_plane_mag = std::sqrt(e_x * e_x + e_y * e_y + e_z * e_z);
      double scale = in_plane_mag > 0.0 ? stored_mag / in_plane_mag : 0.0;
      if (a < h.contact_radius) scale *= a / h.contact_radius;
      e_x *= scale; e_y *= scale; e_z *= scale;
    }
    const double stiffness_step = shear_stiffness * a * dt;
    e_x -= slip_x * stiffness_step; e_y -= slip_y * stiffness_step; e_z -= slip_z * stiffness_step;

    const double eta_t = tangential_damping_ratio * eta_n;
    const double damping_x = slip_x * eta_t, damping_y = slip_y * eta_t, damping_z = slip_z * eta_t;
    double t_x = e_x - damping_x, t_y = e_y - damping_y, t_z = e_z - damping_z;
    const double tangential_mag = std::sqrt(t_x * t_x + t_y * t_y + t_z * t_z);
    const double coulomb_limit = coulomb_cap(friction, normal);
    if (tangential_mag > coulomb_limit) {
      const double ratio = coulomb_limit / tangential_mag;
      t_x *= ratio; t_y *= ratio; t_z *= ratio;
      e_x = t_x + damping_x; e_y = t_y + damping_y; e_z = t_z + damping_z;
    }
    h.elastic_force = {e_x, e_y, e_z};
    h.contact_radius = a;
    fx = nx * normal + t_x; fy = ny * normal + t_y; fz = nz * normal + t_z;
    ftx = t_x; fty = t_y; ftz = t_z;
    normal_out = normal;
  }

  double stored_energy(const ContactKinematics& c, const History& h) const {
    const double a = hertz_contact_radius(c.overlap, c.r_eff);
    const double tangential = a > 0.0 ? 0.5 * norm2(h.elastic_force) / (shear_stiffness * a) : 0.0;
    return 0.4 * kn * a * c.overlap * c.overlap + tangential;
  }
};

}  // namespace intrude
