#pragma once
// The analysis settings of a scenario with its defaults resolved (kernel and cells scaled to
// the grains, the field grid to the intruder and the bed), and their record in summary.json
// so that `intrude analyze` redoes the same fits.
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/coarse_grain.hpp"
#include "analysis/force_analysis.hpp"
#include "analysis/paper_statistics.hpp"
#include "io/scenario.hpp"

namespace intrude {

struct AnalysisGeometry {
  StatisticsGeometry statistics;
  MeridianGrid grid;
};

AnalysisGeometry analysis_geometry(const Scenario& scenario, const Domain& domain, double surface_z_m);

// The grid and box of the in-situ fields, so that `intrude analyze` can coarse-grain saved
// snapshots the same way.
struct SnapshotGeometry {
  Domain domain;
  Axis axis;
  MeridianGrid grid;
  double kernel_width_m = 0.0, surface_z_m = 0.0;
};
nlohmann::json geometry_json(const AnalysisGeometry& geometry, const Domain& domain);
SnapshotGeometry geometry_from_json(const nlohmann::json& json, const std::string& file);

// Smoothing, peak and fit windows scaled to the grain diameter (docs/analysis.md), for a rod
// and grains given directly (a measured trace) ...
ForceAnalysisSettings grain_scaled_settings(double rod_diameter_m, double grain_diameter_m, double grain_density_kg_m3,
                                            double friction, double gravity_m_s2);
// ... or by a scenario, whose [analysis] keys override them, for a bed whose surface (the
// floor's depth below it) is at surface_z_m.
ForceAnalysisSettings force_analysis_settings(const Scenario& scenario, double surface_z_m);
nlohmann::json settings_json(const ForceAnalysisSettings& settings);
// Throws InputError naming `file` for a missing or malformed entry.
ForceAnalysisSettings settings_from_json(const nlohmann::json& json, const std::string& file);

}  // namespace intrude
