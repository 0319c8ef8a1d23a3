#pragma once
// A study folder laid out as `intrude run` writes it (summary.json, and per run a run.json and a
// force.csv, optionally statistics.csv), holding the synthetic force curves of
// synthetic_force.hpp: the input of the analysis and fit tests.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "protocol/analysis_setup.hpp"
#include "synthetic_force.hpp"

namespace intrude::test {

inline void write(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

inline ForceAnalysisSettings synthetic_settings() {
  ForceAnalysisSettings s;
  s.peak_search_depth_m = 0.005;
  s.peak_exclusion_m = 0.004;
  s.peak_fit_min_speed_m_s = 0.4;
  return s;
}

inline std::string force_csv(const ForceTrace& t) {
  std::string out = "time_s,depth_m,force_z_N\n";
  for (std::size_t i = 0; i < t.depth_m.size(); ++i) out += fmt::format("{:.9g},{:.9g},{:.9g}\n", t.time_s[i], t.depth_m[i], t.force_N[i]);
  return out;
}

// In-situ statistics of a synthetic run (the columns intrude run writes): the annulus dilates
// towards t~ = 0.8, the fast grains' momentum peaks at t~ = 1, the mean momentum falls as 1/t~,
// and mu g M_moving follows the quasi-static force. `scale` tells realizations apart.
inline std::string statistics_csv(const SyntheticTruth& truth, const ForceAnalysisSettings& s, double v0, double phi0, double scale) {
  std::string out =
      "time_s,depth_m,t_tilde,phi_center,phi_edge,annulus_v_z_m_s,annulus_phi,fast_momentum_kg_m_s,fast_count,"
      "slow_momentum_kg_m_s,slow_count,mean_moving_momentum_kg_m_s,moving_mass_kg,fast_momentum_speed_kg_m_s,fast_count_speed,"
      "slow_momentum_speed_kg_m_s,slow_count_speed,moving_mass_speed_kg,far_surface_v_z_m_s,far_moving_mass_kg\n";
  for (double z = 0.001; z <= truth.max_depth_m + 1e-12; z += 0.001) {
    const double t = s.t_tilde(z, v0);
    const double phi = phi0 - 0.004 * scale * (v0 / 0.2) * std::exp(-std::pow(t - 0.8, 2) / 0.1);
    const double fast = 1e-3 * scale * v0 * std::exp(-std::pow(t - 1.0, 2) / 0.05);
    const double mean_p = 1e-4 * scale * v0 / std::max(t, 0.1);
    const double mass = scale * truth.alpha * s.fz_scale() * z / (s.friction * s.gravity_m_s2);
    out += fmt::format("{:.9g},{:.9g},{:.9g},0.6,0.6,{:.9g},{:.9g},{:.9g},10,1e-05,5,{:.9g},{:.9g},{:.9g},10,1e-05,5,{:.9g},0.001,{:.9g}\n",
                       z / v0, z, t, 0.01 * v0, phi, fast, mean_p, mass, fast, mass, 0.1 * mass);
  }
  return out;
}

struct SyntheticStudy {
  std::vector<double> speeds{0.3, 0.6, 1.0, 1.6};
  int realizations = 1;       // folders v<speed> and v<speed>_r<k>, as intrude run names them
  bool statistics = false;    // each run also writes statistics.csv
  // What every run.json records; an empty bed checksum is not written (a build before the key).
  std::string commit = "0123456789ab";
  std::string bed_checksum = "00000000000000aa";
};

// The runs of SyntheticTruth{} at the given speeds under `name` in the temporary folder, in
// plan order (speeds outer, realizations inner: task K is runs[K]).
inline std::filesystem::path synthetic_study(const std::string& name, const SyntheticStudy& o = {}) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  const SyntheticTruth truth;
  const double phi0 = 0.605;
  nlohmann::json runs = nlohmann::json::array();
  unsigned seed = 7;
  for (double v0 : o.speeds) {
    for (int r = 0; r < o.realizations; ++r) {
      const std::string run = r == 0 ? fmt::format("v{:.3f}", v0) : fmt::format("v{:.3f}_r{}", v0, r);
      write(dir / run / "force.csv", force_csv(synthetic_trace(truth, synthetic_settings(), v0, seed++)));
      nlohmann::json run_json = {{"v0_m_s", v0}, {"realization", r}, {"commit", o.commit}};
      if (!o.bed_checksum.empty()) run_json["bed_checksum"] = o.bed_checksum;
      write(dir / run / "run.json", run_json.dump(2) + "\n");
      nlohmann::json entry = {{"v0_m_s", v0}, {"realization", r}, {"dir", run}, {"force_csv", run + "/force.csv"},
                              {"run_json", run + "/run.json"}};
      if (o.statistics) {
        write(dir / run / "statistics.csv", statistics_csv(truth, synthetic_settings(), v0, phi0, 1.0 + 0.02 * r));
        entry["statistics_csv"] = run + "/statistics.csv";
      }
      runs.push_back(entry);
    }
  }
  const nlohmann::json summary = {{"n_grains", 1000}, {"phi0", phi0}, {"surface_z_m", 0.1},
                                  {"analysis_settings", settings_json(synthetic_settings())}, {"runs", runs}};
  write(dir / "summary.json", summary.dump(2));
  return dir;
}

}  // namespace intrude::test
