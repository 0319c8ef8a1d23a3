#pragma once
// analysis/summary.json of `intrude analyze`: the inputs, the per-speed numbers, the fits, and
// the table of our numbers beside the paper's (docs/analysis.md, "The report's table").
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/force_analysis.hpp"
#include "app/analysis_outputs.hpp"

namespace intrude {

nlohmann::json number_or_null(double v);

// `missing_tasks`: the study's tasks not yet done (docs/analysis-files.md, "Partial studies");
// the numbers that need them are pending in `analysis` and `moving`.
nlohmann::json analysis_summary(const ForceAnalysis& analysis, const ForceAnalysisSettings& settings, double phi0,
                                double phi0_uncertainty, const MovingMassFit& moving, const SurfaceStrips& strips,
                                const char* source, const std::vector<int>& missing_tasks);

}  // namespace intrude
