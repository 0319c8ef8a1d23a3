#pragma once
// `intrude analyze` on a path study (intruder.mode = "path"): per run and per segment of the
// path (from one knot to the next), the mean load and depth over the rows in it, with the
// segment's velocity. The raw material of a resistive-force fit; written as
// analysis/summary.json and analysis/path_segments.csv (docs/analysis-files.md).
#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/study_tasks.hpp"

namespace intrude {

void analyze_path_study(const std::filesystem::path& dir, const nlohmann::json& summary, const StudyTasks& tasks);

}  // namespace intrude
