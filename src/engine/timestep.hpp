#pragma once
// The Hertz contact time that bounds the time step: the shortest undamped impact any contact
// of this system can make at the stated largest impact speed.
#include <algorithm>
#include <cmath>

#include "contact/effective_pair.hpp"
#include "contact/law_table.hpp"
#include "contact/materials.hpp"
#include "core/particles.hpp"

namespace intrude {

// Shortest t_c over grain-grain contacts (between the two smallest grains of each material
// pair) and grain-body contacts. Contact time grows with size, so the smallest grains rule.
template <class Law>
double shortest_contact_time(const Particles& p, const LawTable<Law>& laws, double max_impact_speed) {
  std::vector<double> smallest(laws.n_materials, INFINITY), mass_of(laws.n_materials, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.radius[i] < smallest[p.material[i]]) {
      smallest[p.material[i]] = p.radius[i];
      mass_of[p.material[i]] = p.mass[i];
    }
  }
  double t_c = INFINITY;
  for (std::size_t a = 0; a < laws.n_materials; ++a) {
    if (!std::isfinite(smallest[a])) continue;
    for (std::size_t b = 0; b < laws.n_materials; ++b) {
      if (!std::isfinite(smallest[b])) continue;
      const double r_eff = effective_radius(smallest[a], smallest[b]);
      const double m_eff = effective_mass(mass_of[a], mass_of[b]);
      t_c = std::min(t_c, hertz_contact_time(laws.between(static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b)).kn,
                                             r_eff, m_eff, max_impact_speed));
    }
    for (std::size_t body = 0; body < laws.n_bodies; ++body) {
      t_c = std::min(t_c, hertz_contact_time(laws.with_body(static_cast<std::uint8_t>(a), body).kn, smallest[a],
                                             mass_of[a], max_impact_speed));
    }
  }
  return t_c;
}

}  // namespace intrude
