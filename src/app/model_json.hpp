#pragma once
// MODEL.json of `intrude fit` (docs/predictor.md): the model's grains, constants with their
// uncertainties (null where there is none), the range it was fitted to, and its sources.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/intrusion_model.hpp"

namespace intrude {

struct ModelSource {
  std::string dir;
  std::string fingerprint;  // FNV-1a of the study's analysis/summary.json bytes
  std::string commit;       // the build that ran the study (its bed.json)
};

nlohmann::json model_to_json(const IntrusionModel& model, const std::vector<ModelSource>& sources);
// InputError naming the file and the key for anything missing or out of range.
IntrusionModel read_model(const std::filesystem::path& path);

}  // namespace intrude
