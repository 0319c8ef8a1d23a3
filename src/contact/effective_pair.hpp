#pragma once
// The two-grain reductions every contact law takes: the effective radius R_i R_j / (R_i + R_j)
// and the effective (reduced) mass m_i m_j / (m_i + m_j). Against a body, which has neither a
// finite radius nor a finite mass, they are the grain's own radius and mass.
//
// Templates, so that the vector kernels use the same expressions on whole registers (GCC's
// vector types take the arithmetic operators): one formula, one rounding order, everywhere.
namespace intrude {

template <class T>
inline T effective_radius(T ri, T rj) {
  return ri * rj / (ri + rj);
}

template <class T>
inline T effective_mass(T mi, T mj) {
  return mi * mj / (mi + mj);
}

}  // namespace intrude
