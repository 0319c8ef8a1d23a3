#include "protocol/realizations.hpp"

#include <fmt/format.h>

#include <cmath>

namespace intrude {

std::vector<PlannedRun> plan_runs(const Scenario& s) {
  const IntruderSpec& in = s.intruder;
  const int m = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(in.realizations))));
  std::vector<PlannedRun> runs;
  for (std::size_t i = 0; i < in.speeds_m_s.size(); ++i) {
    const double v0 = in.speeds_m_s[i];
    const double depth = in.max_depths_m.empty() ? in.max_depth_m : in.max_depths_m[i];
    for (int k = 0; k < in.realizations; ++k) {
      const double dx = s.container.length_x_m * static_cast<double>(k % m) / m;
      const double dy = s.container.length_y_m * static_cast<double>(k / m) / m;
      const std::string dir = k == 0 ? fmt::format("v{:.3f}", v0) : fmt::format("v{:.3f}_r{}", v0, k);
      runs.push_back({v0, k, dx, dy, k == 0 ? depth : std::min(depth, in.realization_depth_m.value_or(depth)), dir});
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
