#pragma once
// `intrude predict MODEL.json --speed V [...]`: the model's force curve for one speed, rod
// diameter, gravity and shape, as CSV, in milliseconds and without the engine
// (docs/predictor.md). Warns on stderr outside the range the model was fitted to.
#include <optional>
#include <string>
#include <vector>

namespace intrude {

struct PredictOptions {
  std::string model_path;
  double speed_m_s = 0.0;
  std::optional<double> diameter_m, gravity_m_s2, max_depth_m;
  std::string shape = "rod";
  double half_angle_deg = 30.0;
  bool band = false;  // add force_low_N and force_high_N (+- 1 sigma)
  std::optional<std::string> out_path;  // default stdout
  // With an RFT model (intrude fit --rft): the scenario whose plate and motion to predict.
  std::optional<std::string> scenario_path;
  std::vector<std::string> overrides;  // --set KEY=VALUE on that scenario, as intrude run takes them
};

void predict_curve(const PredictOptions& options);

// The CSV of one prediction (the report calls this for every speed of a study with a model).
std::string prediction_csv(const PredictOptions& options, bool warn);

}  // namespace intrude
