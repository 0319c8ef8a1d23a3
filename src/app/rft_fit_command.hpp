#pragma once
// `intrude fit --rft STUDY_DIR... [--out MODEL.json]`: Li et al.'s resistive-force map
// (analysis/rft_fit.hpp) fitted to plates moved along paths (docs/rft.md). Each analysed
// path study gives one sample per run and per segment of constant velocity without turning:
// the plate's steady mean force (the segment's second half) over its area L W and the depth of
// its centre, at its tilt and its direction of motion in Li's angles.
#include <optional>
#include <string>
#include <vector>

namespace intrude {

void fit_rft_model(const std::vector<std::string>& study_dirs, const std::optional<std::string>& out_path);

}  // namespace intrude
