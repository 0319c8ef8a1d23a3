#pragma once
// A study folder laid out as `intrude run` writes it (summary.json and one force.csv per speed),
// holding the synthetic force curves of synthetic_force.hpp: the input of the analysis and fit
// tests.
#include <filesystem>
#include <fstream>
#include <string>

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

// Speeds 0.3, 0.6, 1.0 and 1.6 m/s of SyntheticTruth{} under `name` in the temporary folder.
inline std::filesystem::path synthetic_study(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  const SyntheticTruth truth;
  nlohmann::json runs = nlohmann::json::array();
  unsigned seed = 7;
  for (double v0 : {0.3, 0.6, 1.0, 1.6}) {
    const std::string run = fmt::format("v{:.3f}", v0);
    write(dir / run / "force.csv", force_csv(synthetic_trace(truth, synthetic_settings(), v0, seed++)));
    runs.push_back({{"v0_m_s", v0}, {"dir", run}, {"force_csv", run + "/force.csv"}});
  }
  const nlohmann::json summary = {{"n_grains", 1000}, {"phi0", 0.605}, {"surface_z_m", 0.1},
                                  {"analysis_settings", settings_json(synthetic_settings())}, {"runs", runs}};
  write(dir / "summary.json", summary.dump(2));
  return dir;
}

}  // namespace intrude::test
