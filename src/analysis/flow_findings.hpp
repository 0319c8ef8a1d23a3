#pragma once
// The paper's findings about the flow around the rod, as numbers from the in-situ statistics
// of one speed (docs/analysis.md, "Flow findings"):
//   Fig. 3(d, e): the annulus dilates "by up to four percentage points" before t~ = 1, and the
//                 dilation collapses when divided by v0/v_c;
//   Fig. 4:       near the surface the strip's v_z "transitions from positive to negative once
//                 t~ > 1";
//   Fig. 5(a):    the momentum of the fastest grains "decreases sharply at t~ = 1";
//   Fig. 5(c):    the mean momentum per moving grain "appears to follow a 1/t~ relationship"
//                 past t~ = 1.
#include <optional>
#include <span>
#include <vector>

#include "analysis/curve_fits.hpp"

namespace intrude {

// One speed's statistics rows, in order of depth.
struct FlowSeries {
  double v0_m_s = 0.0;
  std::vector<double> t_tilde, annulus_phi, fast_momentum, mean_moving_momentum;
};

struct FlowFindings {
  double v0_m_s = 0.0;
  // The largest phi0 - phi of the annulus before t~ = 1 (a fraction), and where it comes.
  std::optional<double> max_dilation, max_dilation_t_tilde;
  // Where the fast grains' summed momentum (lightly smoothed) is largest, past the first row.
  std::optional<double> fast_momentum_peak_t_tilde;
  // d log p / d log t~ of the mean momentum per moving grain over t~ >= 1 (the paper: -1).
  std::optional<Estimate> mean_momentum_exponent;
  double max_t_tilde = 0.0;
};

FlowFindings flow_findings(const FlowSeries& series, double phi0);

// The first t~ at which a sequence of (t~, v_z) samples, in order of t~, goes from positive to
// not positive (linear interpolation between the two); nothing if it never does.
std::optional<double> sign_change_t_tilde(std::span<const double> t_tilde, std::span<const double> v_z);

}  // namespace intrude
