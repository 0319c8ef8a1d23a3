#include "protocol/scenario_physics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "contact/materials.hpp"
#include "core/error.hpp"

namespace intrude {

namespace {

double safe_timestep(const Scenario& sc, double stiffness_factor, double impact_speed_m_s) {
  const double r_min = 0.5 * sc.grains.diameter_m * (1.0 - 0.5 * sc.grains.polydispersity);
  const double m_min = 4.0 / 3.0 * M_PI * r_min * r_min * r_min * sc.grains.density_kg_m3;
  const double kn = sc.contact.law == ContactLawKind::hertz_history
                        ? sc.contact.kn_pa
                        : 4.0 / 3.0 * effective_young_modulus({sc.contact.young_modulus_pa, sc.contact.poisson_ratio},
                                                              Material{sc.contact.young_modulus_pa, sc.contact.poisson_ratio});
  return hertz_contact_time(stiffness_factor * kn, 0.5 * r_min, 0.5 * m_min, impact_speed_m_s) / 10.0;
}

}  // namespace

double max_safe_timestep_s(const Scenario& sc) { return safe_timestep(sc, 1.0, fastest_impact_m_s(sc)); }

double rain_impact_speed_m_s(const Scenario& sc) {
  const PreparationSpec& p = sc.preparation;
  const double drop = p.rain_fall_height_m + rain_geometry(sc).layer_m;
  return std::sqrt(p.rain_speed_m_s * p.rain_speed_m_s + 2.0 * sc.gravity_m_s2 * drop);
}

double max_safe_preparation_timestep_s(const Scenario& sc) {
  return safe_timestep(sc, sc.preparation.stiffness_factor, rain_impact_speed_m_s(sc));
}

double preparation_timestep_s(const Scenario& sc) {
  return sc.preparation.timestep_s ? *sc.preparation.timestep_s : max_safe_preparation_timestep_s(sc);
}

double relaxation_timestep_s(const Scenario& sc) { return safe_timestep(sc, 1.0, rain_impact_speed_m_s(sc)); }

RainGeometry rain_geometry(const Scenario& sc) {
  const PreparationSpec& p = sc.preparation;
  // The batch period that leaves a layer at kRainLayerPacking: q tau = phi_l (v tau + g tau^2 / 2);
  // at least kRainMinPeriod_s, in whole milliseconds.
  const double q_over_phi = p.rain_flux_m_s / kRainLayerPacking;
  double period = q_over_phi > p.rain_speed_m_s ? 2.0 * (q_over_phi - p.rain_speed_m_s) / sc.gravity_m_s2 : 0.0;
  period = std::max(period, kRainMinPeriod_s);
  period = std::round(period / kPreparationChunk_s) * kPreparationChunk_s;
  const double layer = p.rain_speed_m_s * period + 0.5 * sc.gravity_m_s2 * period * period;
  return {period, layer};
}

double fastest_impact_m_s(const Scenario& sc) {
  const PreparationSpec& p = sc.preparation;
  double v_max = 0.0;
  if (p.method == PreparationMethod::lattice) {
    v_max = std::sqrt(2.0 * sc.gravity_m_s2 * p.bed_height_m * p.guess_packing / p.insertion_packing);
  } else {
    v_max = rain_impact_speed_m_s(sc);
  }
  // A spinning intruder's surface moves faster than its reference point, by |w| r at its rim.
  const IntruderSpec& in = sc.intruder;
  double rim_m = 0.5 * in.diameter_m;
  if (in.shape == IntruderShape::plate) rim_m = 0.5 * std::sqrt(in.length_m * in.length_m + in.width_m * in.width_m + in.thickness_m * in.thickness_m);
  if (in.shape == IntruderShape::cone) rim_m = (in.max_depth_m + in.start_gap_m) * std::tan(in.half_angle_rad);
  const double spin_m_s = norm(in.spin_rad_s) * rim_m;
  for (double v : in.speeds_m_s) v_max = std::max(v_max, v + spin_m_s);
  return v_max;
}

double settled_speed_m_s(const Scenario& sc) {
  if (sc.preparation.settled_speed_m_s) return *sc.preparation.settled_speed_m_s;
  const double v_min = *std::min_element(sc.intruder.speeds_m_s.begin(), sc.intruder.speeds_m_s.end());
  return v_min / 320.0 / 10.0;
}

void check_scenario_physics(const Scenario& sc) {
  auto g = [](double v) { return fmt::format("{:g}", v); };
  const PreparationSpec& prep = sc.preparation;
  if (prep.method == PreparationMethod::rain && prep.bed_file.empty()) {
    const RainGeometry rain = rain_geometry(sc);
    const double top = prep.bed_height_m + prep.rain_fall_height_m + rain.layer_m + sc.grains.diameter_m;
    if (top >= sc.container.height_m) {
      throw InputError("container.height", g(sc.container.height_m),
                       fmt::format("must hold the rain's insertion layer above the full bed: > {:g} m (bed_height + "
                                   "rain_fall_height + the layer, {:.3g} m, + a grain)", top, rain.layer_m));
    }
    const double safe = max_safe_preparation_timestep_s(sc);
    if (preparation_timestep_s(sc) > safe && !sc.run.allow_unsafe_timestep) {
      throw InputError(prep.timestep_s ? "preparation.timestep" : "preparation.stiffness_factor",
                       g(prep.timestep_s ? *prep.timestep_s : prep.stiffness_factor),
                       fmt::format("gives a time step while raining of {:g} s; it must be <= t_c/10 = {:g} s (Hertz "
                                   "contact time of the smallest grains at {:g} m/s with the softened contacts)",
                                   preparation_timestep_s(sc), safe, rain_impact_speed_m_s(sc)));
    }
  }
  // Time step: a tenth of the Hertz contact time of the smallest grains at the fastest impact
  // (the intruder, or a grain falling through the loose fill).
  const double safe = max_safe_timestep_s(sc);
  if (sc.run.timestep_s > safe && !sc.run.allow_unsafe_timestep) {
    throw InputError("run.timestep", g(sc.run.timestep_s),
                     fmt::format("must be <= t_c/10 = {:g} s (Hertz contact time of the smallest grains at {:g} m/s)",
                                 safe, fastest_impact_m_s(sc)));
  }
  // A speed's own step: the same tenth, at the faster of that speed and the preparation's impacts.
  Scenario preparation_only = sc;
  preparation_only.intruder.speeds_m_s = {0.0};
  const double preparation_impact_m_s = fastest_impact_m_s(preparation_only);
  for (std::size_t i = 0; i < sc.intruder.timesteps_s.size(); ++i) {
    const double v = std::max(sc.intruder.speeds_m_s[i], preparation_impact_m_s);
    const double safe_i = safe_timestep(sc, 1.0, v);
    if (sc.intruder.timesteps_s[i] > safe_i && !sc.run.allow_unsafe_timestep) {
      throw InputError("intruder.timesteps", g(sc.intruder.timesteps_s[i]),
                       fmt::format("must be <= t_c/10 = {:g} s for the speed {:g} m/s (Hertz contact time of the smallest "
                                   "grains at {:g} m/s)", safe_i, sc.intruder.speeds_m_s[i], v));
    }
  }
}

Scenario load_scenario(const toml::table& table) {
  Scenario s = parse_scenario(table);
  check_scenario_physics(s);
  return s;
}

}  // namespace intrude
