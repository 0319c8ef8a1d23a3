#pragma once
// `intrude predict RFT_MODEL.json --scenario SCENARIO.toml`: the resistive-force map of
// `intrude fit --rft` applied to the scenario's plate and motion (constant speed along its
// direction, each speed, or its path), at the rows the run would write, without the engine
// (docs/rft.md). Depths are from the free surface, which the prediction puts at z = 0.
#include <string>
#include <vector>

namespace intrude {

// `overrides`: --set KEY=VALUE on the scenario, as intrude run applies them.
std::string rft_prediction_csv(const std::string& model_path, const std::string& scenario_path,
                               const std::vector<std::string>& overrides = {});

}  // namespace intrude
