#pragma once
// The pieces both contact laws share, written once: one contact evaluated through a law's
// per-pair evaluator, and, on plain numbers so that the evaluators stay vectorisable
// (contact/pair_batch.hpp), the Hertz contact radius, the clip of an attractive normal force,
// the tangential slip velocity and the Coulomb cap.
#include <cmath>

#include "contact/kinematics.hpp"

namespace intrude {

// One contact through a law's per-pair evaluator (evaluate_components): each law's evaluate().
template <class Law, class History>
ContactForce evaluate_by_components(const Law& law, const ContactKinematics& c, double dt, History& h) {
  ContactForce f;
  law.evaluate_components(c.normal.x, c.normal.y, c.normal.z, c.overlap, c.v_rel.x, c.v_rel.y, c.v_rel.z, c.spin_sum.x,
                          c.spin_sum.y, c.spin_sum.z, c.r_eff, c.m_eff, dt, h, f.on_i.x, f.on_i.y, f.on_i.z, f.tangential.x,
                          f.tangential.y, f.tangential.z, f.normal);
  return f;
}

// a = sqrt(delta R*): the Hertz contact radius, which scales both laws' stiffness.
inline double hertz_contact_radius(double overlap, double r_eff) { return std::sqrt(overlap * r_eff); }

// The normal force, held at 0 where the dashpot would pull the grains together (LAMMPS
// limit_damping) when `no_attraction`.
inline double clip_attraction(double normal, bool no_attraction) { return no_attraction && normal < 0.0 ? 0.0 : normal; }

// The slip at the contact point: v_rel - n v_n + n x spin_sum.
inline void slip_velocity(double nx, double ny, double nz, double v_normal, double vx, double vy, double vz, double sx,
                          double sy, double sz, double& slip_x, double& slip_y, double& slip_z) {
  slip_x = (vx - nx * v_normal) + (ny * sz - nz * sy);
  slip_y = (vy - ny * v_normal) + (nz * sx - nx * sz);
  slip_z = (vz - nz * v_normal) + (nx * sy - ny * sx);
}

// The largest tangential force Coulomb allows: mu |F_n|.
inline double coulomb_cap(double friction, double normal) { return friction * std::fabs(normal); }

}  // namespace intrude
