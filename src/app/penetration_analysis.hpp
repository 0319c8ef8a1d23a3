#pragma once
// `intrude analyze` of a free-flight or constant-force study (docs/dynamic-intrusion.md): per
// run the final depth and stopping time, Katsuragi & Durian's k and d1 and the depth and time
// their law gives back, the energy balance; across runs Uehara's depth against H (free
// flight) or the final depth against the quasi-static law's (constant force). Written to
// DIR/analysis/penetration.csv and DIR/analysis/summary.json.
#include <filesystem>

#include <nlohmann/json.hpp>

namespace intrude {

void analyze_penetration_study(const std::filesystem::path& dir, const nlohmann::json& summary);

}  // namespace intrude
