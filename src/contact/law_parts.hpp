#pragma once
// The pieces both contact laws share, written once: the Hertz contact radius, the clip of an
// attractive normal force, the tangential slip velocity and the Coulomb cap. Plain numbers in
// and out, so that the laws' per-pair evaluators stay vectorisable (contact/pair_batch.hpp).
#include <cmath>

namespace intrude {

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
