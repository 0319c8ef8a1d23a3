#include "protocol/analysis_setup.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.hpp"

namespace intrude {

AnalysisGeometry analysis_geometry(const Scenario& sc, const Domain& domain, double surface_z) {
  const double d = sc.grains.diameter_m, D = sc.intruder.diameter_m;
  const AnalysisSpec& a = sc.analysis;
  AnalysisGeometry g;
  g.statistics = {{0.0, 0.0}, D, d, surface_z, a.kernel_width_m.value_or(0.5 * d)};
  const Vec3 box = domain.length();
  // The far field: beyond 2 D, or the outer quarter of the half-width in a narrower box.
  g.statistics.far_field_radius_m = std::min(2.0 * D, 0.375 * std::min(box.x, box.y));
  const double radius = a.field_radius_m.value_or(std::min({2.5 * D, 0.5 * box.x, 0.5 * box.y}));
  const double cell = a.cell_size_m.value_or(0.5 * d);
  const double z_hi = surface_z + 2.0 * d;
  const double z_lo = std::max(0.0, surface_z - sc.intruder.max_depth_m - D);
  g.grid.cell_r_m = g.grid.cell_z_m = cell;
  g.grid.n_r = static_cast<std::size_t>(std::ceil(radius / cell));
  g.grid.n_z = static_cast<std::size_t>(std::ceil((z_hi - z_lo) / cell));
  g.grid.z_lo_m = z_hi - static_cast<double>(g.grid.n_z) * cell;
  return g;
}

nlohmann::json geometry_json(const AnalysisGeometry& g, const Domain& d) {
  return {{"axis_m", {g.statistics.axis.x_m, g.statistics.axis.y_m}},
          {"far_field_radius_m", g.statistics.far_field_radius_m},
          {"kernel_width_m", g.statistics.kernel_width_m},
          {"surface_z_m", g.statistics.surface_z_m},
          {"cell_size_m", g.grid.cell_r_m},
          {"n_r", g.grid.n_r},
          {"n_z", g.grid.n_z},
          {"z_lo_m", g.grid.z_lo_m},
          {"domain_lo_m", {d.lo.x, d.lo.y, d.lo.z}},
          {"domain_hi_m", {d.hi.x, d.hi.y, d.hi.z}},
          {"periodic", {d.periodic[0], d.periodic[1], d.periodic[2]}}};
}

SnapshotGeometry geometry_from_json(const nlohmann::json& j, const std::string& file) {
  try {
    SnapshotGeometry g;
    g.axis = {j.at("axis_m").at(0).get<double>(), j.at("axis_m").at(1).get<double>()};
    g.kernel_width_m = j.at("kernel_width_m").get<double>();
    g.surface_z_m = j.at("surface_z_m").get<double>();
    g.grid.cell_r_m = g.grid.cell_z_m = j.at("cell_size_m").get<double>();
    g.grid.n_r = j.at("n_r").get<std::size_t>();
    g.grid.n_z = j.at("n_z").get<std::size_t>();
    g.grid.z_lo_m = j.at("z_lo_m").get<double>();
    auto vec3 = [&](const char* key) {
      return Vec3{j.at(key).at(0).get<double>(), j.at(key).at(1).get<double>(), j.at(key).at(2).get<double>()};
    };
    g.domain.lo = vec3("domain_lo_m");
    g.domain.hi = vec3("domain_hi_m");
    for (std::size_t k = 0; k < 3; ++k) g.domain.periodic[k] = j.at("periodic").at(k).get<bool>();
    if (!(g.kernel_width_m > 0.0 && g.grid.cell_r_m > 0.0 && g.grid.n_r > 0 && g.grid.n_z > 0 && g.grid.n_r * g.grid.n_z < 100000000)) {
      throw InputError(file, "analysis_geometry", "must describe a non-empty grid with a positive kernel width");
    }
    return g;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "analysis_geometry", std::string("must hold the field grid: ") + e.what());
  }
}

ForceAnalysisSettings grain_scaled_settings(double rod_diameter_m, double grain_diameter_m, double grain_density_kg_m3,
                                            double friction, double gravity_m_s2) {
  const double d = grain_diameter_m;
  ForceAnalysisSettings s;
  s.rod_diameter_m = rod_diameter_m;
  s.grain_diameter_m = d;
  s.grain_density_kg_m3 = grain_density_kg_m3;
  s.friction = friction;
  s.gravity_m_s2 = gravity_m_s2;
  s.smoothing_depth_m = d;
  s.peak_smoothing_depth_m = 0.25 * d;
  s.peak_search_depth_m = 2.5 * d;  // the top layer or two (the paper: the peak comes as the rod enters the top layer)
  s.peak_exclusion_m = 2.0 * d;
  s.alpha_min_window_m = 5.0 * d;
  s.floor_clearance_m = 2.0 * rod_diameter_m;
  s.peak_fit_min_speed_m_s = 2.0 * std::sqrt(2.0 * gravity_m_s2 * d);
  return s;
}

ForceAnalysisSettings force_analysis_settings(const Scenario& sc, double surface_z_m) {
  const AnalysisSpec& a = sc.analysis;
  ForceAnalysisSettings s = grain_scaled_settings(sc.intruder.diameter_m, sc.grains.diameter_m, sc.grains.density_kg_m3,
                                                  sc.contact.friction, sc.gravity_m_s2);
  s.smoothing_depth_m = a.smoothing_depth_m.value_or(s.smoothing_depth_m);
  s.alpha_min_t_tilde = a.alpha_min_t_tilde;
  s.alpha_min_window_m = a.alpha_min_window_m.value_or(s.alpha_min_window_m);
  s.peak_fit_min_speed_m_s = a.peak_fit_min_speed_m_s.value_or(s.peak_fit_min_speed_m_s);
  s.floor_clearance_m = a.floor_clearance_m.value_or(s.floor_clearance_m);
  s.bed_depth_m = surface_z_m;
  return s;
}

namespace {

// Every setting under its summary.json name: one list for writing and reading.
using SettingMember = double ForceAnalysisSettings::*;
constexpr std::pair<const char*, SettingMember> kSettingKeys[] = {
    {"rod_diameter_m", &ForceAnalysisSettings::rod_diameter_m},
    {"grain_diameter_m", &ForceAnalysisSettings::grain_diameter_m},
    {"grain_density_kg_m3", &ForceAnalysisSettings::grain_density_kg_m3},
    {"friction", &ForceAnalysisSettings::friction},
    {"gravity_m_s2", &ForceAnalysisSettings::gravity_m_s2},
    {"smoothing_depth_m", &ForceAnalysisSettings::smoothing_depth_m},
    {"peak_smoothing_depth_m", &ForceAnalysisSettings::peak_smoothing_depth_m},
    {"peak_search_depth_m", &ForceAnalysisSettings::peak_search_depth_m},
    {"peak_exclusion_m", &ForceAnalysisSettings::peak_exclusion_m},
    {"alpha_min_t_tilde", &ForceAnalysisSettings::alpha_min_t_tilde},
    {"alpha_min_window_m", &ForceAnalysisSettings::alpha_min_window_m},
    {"bed_depth_m", &ForceAnalysisSettings::bed_depth_m},
    {"floor_clearance_m", &ForceAnalysisSettings::floor_clearance_m},
    {"peak_fit_min_speed_m_s", &ForceAnalysisSettings::peak_fit_min_speed_m_s},
};

}  // namespace

nlohmann::json settings_json(const ForceAnalysisSettings& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, member] : kSettingKeys) j[key] = s.*member;
  return j;
}

ForceAnalysisSettings settings_from_json(const nlohmann::json& j, const std::string& file) {
  ForceAnalysisSettings s;
  for (const auto& [key, member] : kSettingKeys) {
    // A study of measured traces may not know its bed: alpha's window then runs to the end.
    const std::string_view name = key;
    if ((name == "bed_depth_m" || name == "floor_clearance_m") && (!j.contains(key) || j[key].is_null())) continue;
    if (!j.contains(key) || !j[key].is_number()) {
      throw InputError(file, std::string("analysis_settings.") + key, "must hold a number (rerun intrude run to rewrite it)");
    }
    s.*member = j[key].get<double>();
  }
  return s;
}

}  // namespace intrude
