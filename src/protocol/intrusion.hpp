#pragma once
// Constant-speed intrusion: the intruder starts just above the grains beneath it and is driven
// down at v0 until its lowest point is max_depth below the free surface. Each sample row is the
// mean load over the steps since the previous row (one row per sample_depth of travel).
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "engine/engine.hpp"
#include "io/scenario.hpp"

namespace intrude {

// The intruder with its lowest point at `tip` on the z axis through `axis_xy`.
Body make_intruder(const IntruderSpec& spec, const Vec3& tip);

// Height of the lowest point of the intruder (tip) for a body made by make_intruder.
double intruder_tip_z(const IntruderSpec& spec, const Body& body);

struct ForceSample {
  double time_s, depth_m, tip_z_m;
  Vec3 force_N, torque_N_m;  // mean load of the grains on the intruder since the last row
  double contacts;            // mean number of touching grains
};

struct IntrusionProgress {
  double time_s, depth_m, fraction_done;
};

struct IntrusionResult {
  std::vector<ForceSample> samples;
  double start_tip_z_m;
  std::uint64_t steps;
};

// `engine` holds the settled bed; body `intruder_index` is the intruder (parked); it is moved
// to the start and driven. The engine is consumed: pass a copy per speed.
// `snapshot` is called with the grains when the tip first passes each of run.snapshot_depths.
// `analysis` probes are called every step (they decide themselves when to act).
using SnapshotSink = std::function<void(double depth_m, const Particles& grains)>;

template <class Law>
IntrusionResult drive_intruder(Engine<Law> engine, std::size_t intruder_index, const Scenario& scenario, double v0,
                               double surface_z, const std::function<void(const IntrusionProgress&)>& progress,
                               const SnapshotSink& snapshot = {}, std::span<Probe* const> analysis = {});

}  // namespace intrude
