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

// rod_study: an analysed constant-speed rod study; its alpha gives zeta = 4 alpha mu rho_g g / pi
// (the rod's bottom a flat plate pushed down: F = zeta (pi D^2/4) z = alpha mu rho_g g D^2 z),
// written beside the plates' zeta.
// local: every leading patch of each run's stress map a sample (any shape), instead of each
// segment's plate-level mean.
void fit_rft_model(const std::vector<std::string>& study_dirs, const std::optional<std::string>& out_path,
                   const std::optional<std::string>& rod_study = std::nullopt, bool local = false);

}  // namespace intrude
