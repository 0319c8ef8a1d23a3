#include "contact/materials.hpp"

#include <cmath>

namespace intrude {

double effective_young_modulus(const Material& a, const std::optional<Material>& b) {
  double compliance = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus;
  if (b) compliance += (1.0 - b->poisson_ratio * b->poisson_ratio) / b->young_modulus;
  return 1.0 / compliance;
}

double effective_shear_modulus(const Material& a, const std::optional<Material>& b) {
  auto shear = [](const Material& m) { return m.young_modulus / (2.0 * (1.0 + m.poisson_ratio)); };
  double compliance = (2.0 - a.poisson_ratio) / shear(a);
  if (b) compliance += (2.0 - b->poisson_ratio) / shear(*b);
  return 1.0 / compliance;
}

double restitution_damping_alpha(double restitution) {
  if (restitution >= 1.0) return 0.0;
  const double log_e = std::log(restitution);
  return std::sqrt(5.0) * (-log_e) / std::sqrt(M_PI * M_PI + log_e * log_e);
}

HertzMindlinLaw make_hertz_mindlin(const Material& a, const std::optional<Material>& b,
                                   const MindlinOptions& options) {
  HertzMindlinLaw law;
  law.kn = 4.0 / 3.0 * effective_young_modulus(a, b);
  law.shear_stiffness = 8.0 * effective_shear_modulus(a, b);
  law.damping_alpha = restitution_damping_alpha(options.restitution);
  law.tangential_damping_ratio = options.tangential_damping_ratio;
  law.friction = options.friction;
  law.no_attraction = options.no_attraction;
  return law;
}

double hertz_max_overlap(double kn, double r_eff, double m_eff, double speed) {
  return std::pow(5.0 * m_eff * speed * speed / (4.0 * kn * std::sqrt(r_eff)), 0.4);
}

double hertz_contact_time(double kn, double r_eff, double m_eff, double speed) {
  return 2.9432752 * hertz_max_overlap(kn, r_eff, m_eff, speed) / speed;
}

}  // namespace intrude
