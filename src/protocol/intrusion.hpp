#pragma once
// Intrusion in one of three modes (intruder.mode). Constant speed: the intruder starts just
// above the grains beneath it and is driven at v0 along intruder.direction_deg (straight down
// unless a plate is given another) until its lowest point is max_depth below the free surface;
// one row per sample_depth of depth. Free flight: it starts there at v0 (the
// impact speed) and moves under gravity and the grains' load until it has stopped. Constant
// force: it starts at rest on the grains with a downward force besides its weight, until it has
// stopped. The dynamic modes write one row per sample_interval of time and end at the first
// chunk boundary after the stop, at max_depth, or after max_time. Each row is the mean load
// over the steps since the previous row, with the tip and the speed at the row's end.
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "engine/engine.hpp"
#include "io/scenario.hpp"

namespace intrude {

// The intruder with its lowest point at height tip.z, on the vertical line through `tip`
// (the rod's, sphere's and cone's axis; the plate's centre, tilted by intruder.attack_angle_deg).
Body make_intruder(const IntruderSpec& spec, const Vec3& tip);

// Height of the lowest point of the intruder (tip) for a body made by make_intruder.
double intruder_tip_z(const IntruderSpec& spec, const Body& body);

// Whether the in-situ analysis runs: its probes follow an axisymmetric intruder on the z axis
// driven straight down at constant speed, so not a dynamic mode's, nor a plate.
bool in_situ_analysis(const IntruderSpec& spec);

// The unit direction of motion at intruder.speeds (intruder.direction_deg, in the x-z plane).
Vec3 motion_direction(const IntruderSpec& spec);

struct ForceSample {
  double time_s, depth_m, tip_z_m;
  Vec3 force_N, torque_N_m;  // mean load of the grains on the intruder since the last row
  double contacts;            // mean number of touching grains
  double speed_m_s;           // downward speed of the intruder
  // At the row's end: the body's reference point (Body::origin), its velocity and angular
  // velocity, and its orientation as its own x and z axes (Body::side_axis, Body::axis).
  Vec3 position_m;
  Vec3 velocity_m_s, angular_velocity_rad_s;
  Vec3 own_x, own_z;
};

// When a dynamic run's intruder first stops: its downward speed first below 1 % of the
// reference, which is the impact speed in free flight and the peak speed under a constant force.
struct StopState {
  double peak_speed_m_s = 0.0;
  std::uint8_t stopped = 0;  // a byte: checkpointed as its bytes
  double stop_time_s = 0.0;  // since the run's start
  double stop_depth_m = 0.0;
};

// The mass, guide, moment of inertia and applied force of a dynamic intruder.
BodyDynamics intruder_dynamics(const IntruderSpec& spec, double load_N);

struct IntrusionProgress {
  double time_s, depth_m, fraction_done;
};

struct IntrusionResult {
  std::vector<ForceSample> samples;
  double start_tip_z_m;
  std::uint64_t steps;
  StopState stop;  // dynamic modes
  double start_time_s;
  double resting_fraction = 0.0;  // with run.rest_speed: the share of grain-steps at rest (of this process's steps)
};

// The loop's own state at a chunk boundary: everything a checkpoint needs besides the engine
// and the analysis probes (which the caller owns).
struct LoadSums {
  std::uint64_t count = 0, contacts = 0;  // steps summed since the last row; contacts summed
  Vec3 force, torque;
};

struct IntrusionState {
  double start_tip_z_m = 0.0;
  std::uint64_t start_step = 0, total_steps = 0, done = 0;
  LoadSums sums;                    // the row being averaged
  std::vector<ForceSample> samples;  // rows so far
  std::uint64_t snapshots_next = 0;  // snapshot depths already written
  StopState stop;
};

// Called at every chunk boundary before the last, before the engine renews its lists there
// (see Engine::restore): the place for a checkpoint.
template <class Law>
using IntrusionBoundary = std::function<void(const Engine<Law>& engine, const IntrusionState& state)>;

// `engine` holds the settled bed; body `intruder_index` is the intruder (parked); it is moved
// to the start and driven. The engine is consumed: pass a copy per speed. In constant-force
// mode the run's force is scenario.intruder.forces_N.front().
// `snapshot` is called with the grains when the tip first passes each of run.snapshot_depths.
// `analysis` probes are called every step (they decide themselves when to act).
using SnapshotSink = std::function<void(double depth_m, const StateView& state)>;

// With `resume`, the engine is the one restored from a checkpoint (intruder already placed and
// moving) and the loop continues from that state.
template <class Law>
IntrusionResult drive_intruder(Engine<Law> engine, std::size_t intruder_index, const Scenario& scenario, double v0,
                               double surface_z, const std::function<void(const IntrusionProgress&)>& progress,
                               const SnapshotSink& snapshot = {}, std::span<Probe* const> analysis = {},
                               const IntrusionState* resume = nullptr, const IntrusionBoundary<Law>& at_boundary = {});

}  // namespace intrude
