#include "protocol/realizations.hpp"

#include <fmt/format.h>

#include <cmath>

namespace intrude {

std::vector<PlannedRun> plan_runs(const Scenario& s) {
  const IntruderSpec& in = s.intruder;
  const int m = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(in.realizations))));
  std::vector<PlannedRun> runs;
  // Constant-force runs are one per force (named f<force>), the others one per speed.
  const bool by_force = in.mode == IntruderMode::constant_force;
  const std::vector<double>& values = by_force ? in.forces_N : in.speeds_m_s;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v0 = by_force ? 0.0 : values[i];
    const double depth = in.max_depths_m.empty() || by_force ? in.max_depth_m : in.max_depths_m[i];
    // A path's one run is named for it (its nominal speed is only the time step's bound).
    const std::string name = in.prescribed_path() ? std::string("path") : fmt::format("{}{:.3f}", by_force ? 'f' : 'v', values[i]);
    const double dt = in.timesteps_s.empty() || by_force ? s.run.timestep_s : in.timesteps_s[i];
    for (int k = 0; k < in.realizations; ++k) {
      const double dx = s.container.length_x_m * static_cast<double>(k % m) / m;
      const double dy = s.container.length_y_m * static_cast<double>(k / m) / m;
      const std::string dir = k == 0 ? name : fmt::format("{}_r{}", name, k);
      runs.push_back({static_cast<int>(runs.size()), v0, k, dx, dy,
                      k == 0 ? depth : std::min(depth, in.realization_depth_m.value_or(depth)), dir, by_force ? values[i] : 0.0,
                      dt});
    }
  }
  return runs;
}

void shift_bed(Particles& p, const Domain& d, double offset_x, double offset_y) {
  if (offset_x == 0.0 && offset_y == 0.0) return;
  const Vec3 l = d.length();
  auto wrap = [](double v, double lo, double length) {
    v -= length * std::floor((v - lo) / length);
    return v >= lo + length ? v - length : v;  // rounding can land a value on the upper edge
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = wrap(p.x[i] - offset_x, d.lo.x, l.x);
    p.y[i] = wrap(p.y[i] - offset_y, d.lo.y, l.y);
  }
}

}  // namespace intrude
