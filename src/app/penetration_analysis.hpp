#pragma once
// `intrude analyze` of a free-flight or constant-force study (docs/dynamic-intrusion.md): per
// run the final depth and stopping time, Katsuragi & Durian's k and d1 and the depth and time
// their law gives back, the energy balance; across runs Uehara's depth against H (free
// flight) or the final depth against the quasi-static law's (constant force). Written to
// DIR/analysis/penetration.csv and DIR/analysis/summary.json.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/study_tasks.hpp"

namespace intrude {

// The done runs are analysed; a missing one is listed in missing_tasks, its entry pending, and
// so is the fit across runs (docs/analysis-files.md, "Partial studies").
void analyze_penetration_study(const std::filesystem::path& dir, const nlohmann::json& summary, const StudyTasks& tasks);

}  // namespace intrude
