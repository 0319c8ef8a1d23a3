#include "protocol/analysis_probes.hpp"

#include <cmath>
#include <utility>

#include "protocol/intrusion.hpp"

namespace intrude {

double TipDepth::tip_z(const StateView& s) const { return intruder_tip_z(*spec, s.bodies[body]); }

StatisticsProbe::StatisticsProbe(TipDepth tip, const Domain& domain, StatisticsGeometry geometry, double v0, double gravity,
                                 double sample_depth)
    : tip_(tip), domain_(domain), geometry_(geometry), v0_(v0),
      t_tilde_per_m_(std::sqrt(gravity / geometry.rod_diameter_m) / v0), sample_depth_(sample_depth) {}

void StatisticsProbe::sample(const StateView& s) {
  const double depth = tip_(s);
  if (depth < static_cast<double>(next_) * sample_depth_) return;
  // Past several sample depths in one step only at absurd speeds; record once.
  while (static_cast<double>(next_) * sample_depth_ <= depth) ++next_;
  rows.push_back({s.time_s, depth, depth * t_tilde_per_m_, paper_statistics(s.particles(), domain_, geometry_, tip_.tip_z(s), v0_)});
}

FieldProbe::FieldProbe(TipDepth tip, const Domain& domain, Axis axis, MeridianGrid grid, double kernel_width, double v0,
                       double gravity, double rod_diameter, std::vector<double> t_tilde)
    : tip_(tip), domain_(domain), axis_(axis), grid_(grid), kernel_width_(kernel_width),
      t_tilde_per_m_(std::sqrt(gravity / rod_diameter) / v0), t_tilde_(std::move(t_tilde)) {}

void FieldProbe::sample(const StateView& s) {
  if (next_ >= t_tilde_.size()) return;
  const double depth = tip_(s);
  if (depth * t_tilde_per_m_ < t_tilde_[next_]) return;
  FieldFrame frame{t_tilde_[next_], s.time_s, depth, coarse_grain_field(s.particles(), domain_, axis_, grid_, kernel_width_), {}};
  frame.slice = bed_slice(s.particles(), domain_, axis_, tip_.surface_z_m);
  frames.push_back(std::move(frame));
  while (next_ < t_tilde_.size() && depth * t_tilde_per_m_ >= t_tilde_[next_]) ++next_;
}

}  // namespace intrude
