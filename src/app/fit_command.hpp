#pragma once
// `intrude fit STUDY_DIR... [--out MODEL.json]`: the intrusion model's constants from finished,
// analysed studies (docs/predictor.md).
#include <optional>
#include <string>
#include <vector>

namespace intrude {

struct FitOptions {
  std::vector<std::string> study_dirs;
  std::optional<std::string> out_path;  // default: the first study's model.json
};

void fit_model(const FitOptions& options);

}  // namespace intrude
