#pragma once
// `intrude fit STUDY_DIR... [--out MODEL.json]`: the intrusion model's constants from finished,
// analysed studies (docs/predictor.md).
#include <optional>
#include <string>
#include <vector>

namespace intrude {

struct FitOptions {
  std::vector<std::string> study_dirs;
  std::optional<std::string> out_path;  // default: the first study's model.json (rft_model.json with rft)
  bool rft = false;  // Li et al.'s resistive-force map from path studies of plates (app/rft_fit_command.hpp)
  // With rft: an analysed rod study whose alpha gives zeta = 4 alpha mu rho_g g / pi to compare.
  std::optional<std::string> rod_study;
  bool local = false;  // with rft: the runs' stress maps, patch by patch, instead of the plates' means
};

void fit_model(const FitOptions& options);

}  // namespace intrude
