#pragma once
// The scenario's contact law as a law table: one grain material; walls and intruders share
// the law with the scenario's wall friction (and, for hertz-mindlin, the grains' material).
#include <cmath>
#include <cstddef>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/law_table.hpp"
#include "contact/materials.hpp"
#include "io/scenario.hpp"

namespace intrude {

template <class Law>
LawTable<Law> grain_laws(const Scenario& s, std::size_t n_bodies);

template <>
inline LawTable<HertzHistoryLaw> grain_laws(const Scenario& s, std::size_t n_bodies) {
  const ContactSpec& c = s.contact;
  HertzHistoryLaw grain{c.kn_pa, c.kt_pa, c.gamma_n, c.gamma_t, c.friction, c.no_attraction};
  HertzHistoryLaw wall = grain;
  wall.friction = c.wall_friction;
  LawTable<HertzHistoryLaw> t = LawTable<HertzHistoryLaw>::uniform(grain, n_bodies);
  t.grain_body.assign(n_bodies, wall);
  return t;
}

template <>
inline LawTable<HertzMindlinLaw> grain_laws(const Scenario& s, std::size_t n_bodies) {
  const ContactSpec& c = s.contact;
  const Material m{c.young_modulus_pa, c.poisson_ratio};
  const HertzMindlinLaw grain =
      make_hertz_mindlin(m, m, {c.restitution, c.friction, c.tangential_damping_ratio, c.no_attraction});
  const HertzMindlinLaw wall =
      make_hertz_mindlin(m, m, {c.restitution, c.wall_friction, c.tangential_damping_ratio, c.no_attraction});
  LawTable<HertzMindlinLaw> t = LawTable<HertzMindlinLaw>::uniform(grain, n_bodies);
  t.grain_body.assign(n_bodies, wall);
  return t;
}

// The contact law while a bed is deposited (protocol/rain.hpp): the contacts softened by
// `stiffness_factor` and the given friction against grains and walls alike. hertz-history:
// k_n and k_t times the factor, both dampings times its 3/5 power, which keeps the restitution
// at every impact speed (the damping's share of the Hertz force scales as gamma k^(-3/5)
// v^(1/5)); hertz-mindlin: the Young modulus times the factor, its damping recalibrated to the
// same restitution.
template <class Law>
LawTable<Law> preparation_laws(const Scenario& s, std::size_t n_bodies, double stiffness_factor, double friction) {
  Scenario soft = s;
  ContactSpec& c = soft.contact;
  const double damping_factor = std::pow(stiffness_factor, 0.6);
  c.kn_pa *= stiffness_factor;
  c.kt_pa *= stiffness_factor;
  c.gamma_n *= damping_factor;
  c.gamma_t *= damping_factor;
  c.young_modulus_pa *= stiffness_factor;
  c.friction = friction;
  c.wall_friction = friction;
  return grain_laws<Law>(soft, n_bodies);
}

}  // namespace intrude
