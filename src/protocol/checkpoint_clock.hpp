#pragma once
// When the next mid-run checkpoint is due: at the first chunk boundary past each multiple of
// run.checkpoint_interval of simulated time, or run.checkpoint_wall_interval of wall time after
// the last one (or the start of this process).
#include <chrono>
#include <cmath>

#include "io/scenario.hpp"

namespace intrude {

using WallClock = std::chrono::steady_clock;

inline double seconds_since(WallClock::time_point t0) {
  return std::chrono::duration<double>(WallClock::now() - t0).count();
}

class CheckpointClock {
 public:
  explicit CheckpointClock(const RunSpec& r, double sim_now)
      : every_(r.checkpoint_interval_s), wall_every_(r.checkpoint_wall_interval_s) {
    set_next(sim_now);
  }
  bool due(double sim_time) const {
    return (every_ > 0.0 && sim_time >= next_sim_) || (wall_every_ > 0.0 && seconds_since(last_) >= wall_every_);
  }
  void taken(double sim_time) {
    set_next(sim_time);
    last_ = WallClock::now();
  }

 private:
  void set_next(double t) { next_sim_ = every_ > 0.0 ? (std::floor(t / every_) + 1.0) * every_ : INFINITY; }
  double every_, wall_every_, next_sim_ = INFINITY;
  WallClock::time_point last_ = WallClock::now();
};

}  // namespace intrude
