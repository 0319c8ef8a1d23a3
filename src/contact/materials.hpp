#pragma once
// Effective contact constants from material properties, the restitution-calibrated damping,
// and the Hertz contact time that sets the time step.
#include <optional>

#include "contact/hertz_mindlin.hpp"
#include "core/material.hpp"

namespace intrude {

// E* = ((1-nu1^2)/E1 + (1-nu2^2)/E2)^-1; a rigid partner (nullopt) contributes nothing.
double effective_young_modulus(const Material& a, const std::optional<Material>& b);
// G* = ((2-nu1)/G1 + (2-nu2)/G2)^-1 with G = E / (2 (1 + nu)).
double effective_shear_modulus(const Material& a, const std::optional<Material>& b);

// alpha(e) of HertzMindlinLaw: the dashpot prefactor that gives restitution e (0 < e <= 1).
double restitution_damping_alpha(double restitution);

struct MindlinOptions {
  double restitution = 1.0;
  double friction = 0.0;
  double tangential_damping_ratio = 0.0;
  bool no_attraction = false;
};
HertzMindlinLaw make_hertz_mindlin(const Material& a, const std::optional<Material>& b,
                                   const MindlinOptions& options);

// Duration of an undamped Hertz impact, F = kn sqrt(R*) delta^(3/2), at approach speed v:
// t_c = 2.9432752 delta_max / v, delta_max = (5 m* v^2 / (4 kn sqrt(R*)))^(2/5).
double hertz_contact_time(double kn, double r_eff, double m_eff, double speed);
double hertz_max_overlap(double kn, double r_eff, double m_eff, double speed);

}  // namespace intrude
