#pragma once
// LAMMPS `pair gran/hertz/history`, term by term:
//   F_n = sqrt(delta R*) (k_n delta - m* gamma_n v_n) n
//   F_t = -sqrt(delta R*) (k_t xi + m* gamma_t v_t),  |F_t| <= mu |F_n|
// xi, the tangential spring, grows by v_t dt, is projected onto the current tangent plane each
// step, and is rescaled at the Coulomb limit so that the capped force is what the spring holds.
#include <cmath>

#include "contact/kinematics.hpp"
#include "contact/law_parts.hpp"

namespace intrude {

struct HertzHistoryLaw {
  struct History {
    Vec3 spring;  // xi, m

    bool active() const { return spring.x != 0.0 || spring.y != 0.0 || spring.z != 0.0; }
    History reversed() const { return {-spring}; }
  };

  // The spring as the engine keeps it per pair-list entry between steps: in single precision
  // (the law computes in double). The list's histories are the force loop's largest array,
  // read and written every step; single precision halves them. The rounding is 6e-8 of the
  // spring per step, far below the spring's own step-to-step change, and the verification
  // tests pass with it (docs/model.md).
  struct StoredHistory {
    float x = 0.0f, y = 0.0f, z = 0.0f;

    static StoredHistory from(const History& h) {
      return {static_cast<float>(h.spring.x), static_cast<float>(h.spring.y), static_cast<float>(h.spring.z)};
    }
    History widen() const { return {{x, y, z}}; }
  };

  double kn = 0.0;          // Pa
  double kt = 0.0;          // Pa
  double gamma_n = 0.0;     // 1/(s m)
  double gamma_t = 0.0;     // 1/(s m)
  double friction = 0.0;    // mu
  bool no_attraction = false;  // clip F_n at 0 (LAMMPS limit_damping)

  ContactForce evaluate(const ContactKinematics& c, double dt, History& h) const {
    return evaluate_by_components(*this, c, dt, h);
  }

  // The per-pair evaluator (contact/pair_batch.hpp): evaluate() on plain numbers (n, delta,
  // v_rel, spin_sum, R*, m*, dt; the history in and out; the force on i, its tangential part and
  // the signed normal force out). GCC vectorises a loop over contacts only if no struct is
  // copied inside it, so the batched force loop calls this, and evaluate() is built on it.
  void evaluate_components(double nx, double ny, double nz, double overlap, double vx, double vy, double vz,
                           double sx, double sy, double sz, double r_eff, double m_eff, double dt, History& h,
                           double& fx, double& fy, double& fz, double& ftx, double& fty, double& ftz,
                           double& normal_out) const {
    double& xi_x = h.spring.x;
    double& xi_y = h.spring.y;
    double& xi_z = h.spring.z;
    const double v_normal = vx * nx + vy * ny + vz * nz;
    const double hertz_factor = hertz_contact_radius(overlap, r_eff);
    const double normal = clip_attraction(hertz_factor * (kn * overlap - m_eff * gamma_n * v_normal), no_attraction);
    double slip_x, slip_y, slip_z;
    slip_velocity(nx, ny, nz, v_normal, vx, vy, vz, sx, sy, sz, slip_x, slip_y, slip_z);
    double spring_x = xi_x + slip_x * dt, spring_y = xi_y + slip_y * dt, spring_z = xi_z + slip_z * dt;
    const double spring_length = std::sqrt(spring_x * spring_x + spring_y * spring_y + spring_z * spring_z);
    const double spring_n = spring_x * nx + spring_y * ny + spring_z * nz;
    spring_x -= nx * spring_n; spring_y -= ny * spring_n; spring_z -= nz * spring_n;

    // Outside the slide branch, so that the compiler takes it out of the batch loop (a divide
    // under a mask is done per lane); the same bits as dividing where it is used.
    const double inv_kt = 1.0 / kt;
    const double damping_coefficient = m_eff * gamma_t;
    const double damping_x = slip_x * damping_coefficient, damping_y = slip_y * damping_coefficient,
                 damping_z = slip_z * damping_coefficient;
    double t_x = -hertz_factor * (spring_x * kt + damping_x);
    double t_y = -hertz_factor * (spring_y * kt + damping_y);
    double t_z = -hertz_factor * (spring_z * kt + damping_z);
    const double tangential_mag = std::sqrt(t_x * t_x + t_y * t_y + t_z * t_z);
    const double coulomb_limit = coulomb_cap(friction, normal);
    if (tangential_mag > coulomb_limit) {
      if (spring_length != 0.0 && kt > 0.0) {
        // Rescale the spring so that it holds exactly the capped force.
        const double ratio = coulomb_limit / tangential_mag;
        spring_x = (spring_x + damping_x * inv_kt) * ratio - damping_x * inv_kt;
        spring_y = (spring_y + damping_y * inv_kt) * ratio - damping_y * inv_kt;
        spring_z = (spring_z + damping_z * inv_kt) * ratio - damping_z * inv_kt;
        t_x *= ratio; t_y *= ratio; t_z *= ratio;
      } else {
        spring_x = spring_y = spring_z = 0.0;
        t_x = t_y = t_z = 0.0;
      }
    }
    xi_x = spring_x; xi_y = spring_y; xi_z = spring_z;
    fx = nx * normal + t_x; fy = ny * normal + t_y; fz = nz * normal + t_z;
    ftx = t_x; fty = t_y; ftz = t_z;
    normal_out = normal;
  }

  // Elastic energy stored in the contact (normal Hertz part plus the tangential spring), J.
  double stored_energy(const ContactKinematics& c, const History& h) const {
    const double hertz_factor = hertz_contact_radius(c.overlap, c.r_eff);
    return 0.4 * kn * hertz_factor * c.overlap * c.overlap + 0.5 * kt * hertz_factor * norm2(h.spring);
  }
};

}  // namespace intrude
