#pragma once
// What a contact law needs to know about one contact, and what it returns. The same structs
// serve grain-grain contacts and grain-body contacts (for a body, R_j and m_j are infinite:
// r_eff = R_i, m_eff = m_i, and v_rel is taken against the body's surface velocity).
#include "core/vec3.hpp"

namespace intrude {

struct ContactKinematics {
  Vec3 normal;       // unit normal pointing from j (or the body) towards i
  double overlap;    // delta = R_i + R_j - r > 0, m
  Vec3 v_rel;        // v_i - v_j at the centres (or v_i - body surface velocity), m/s
  Vec3 spin_sum;     // R_i w_i + R_j w_j (a body contributes through v_rel only), m/s
  double r_eff;      // R* = R_i R_j / (R_i + R_j), m
  double m_eff;      // m* = m_i m_j / (m_i + m_j), kg
};

struct ContactForce {
  Vec3 on_i;            // total force on i (normal + tangential), N; j gets -on_i
  Vec3 tangential;      // tangential part; torque on i is -R_i n x F_t, on j is -R_j n x F_t
  double normal = 0.0;  // signed normal force along n, N (positive = repulsive)
};

}  // namespace intrude
