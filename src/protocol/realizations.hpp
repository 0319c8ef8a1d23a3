#pragma once
// The runs of a study: every speed (every force in constant-force mode), each in intruder.realizations realizations. Realization k
// of a speed drives the rod into the same settled bed shifted sideways by offset k in the
// periodic box (the rod stays on the z axis, so every in-situ field keeps its axis): offsets on
// an m x m grid of the box, m = ceil(sqrt(realizations)), the first at zero. Grains under the
// rod then differ between realizations, as between beds, at the cost of one preparation.
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "core/domain.hpp"
#include "io/scenario.hpp"

namespace intrude {

struct PlannedRun {
  int index;  // position in the plan: what --speed-index takes
  double v0_m_s;
  int realization;
  double offset_x_m, offset_y_m;
  double max_depth_m;
  std::string dir;  // v<speed> (f<force>, path), or v<speed>_r<k> after the first realization
  double load_N = 0.0;  // constant-force mode: the downward force besides the weight (v0 is 0)
  double timestep_s = 0.0;  // this speed's intruder.timesteps entry, else run.timestep
};

std::vector<PlannedRun> plan_runs(const Scenario& scenario);

// Moves every grain by (-offset_x, -offset_y), wrapped into the periodic box.
void shift_bed(Particles& grains, const Domain& domain, double offset_x_m, double offset_y_m);

}  // namespace intrude
