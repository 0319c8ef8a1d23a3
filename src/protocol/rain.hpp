#pragma once
// Bed preparation by rain (preparation.method = "rain", docs/scenario.md), as LAMMPS's
// `fix pour` does it: batches of grains are placed at random, without overlaps, in a layer a
// set height above the growing bed, at a set volume flux, and fall onto it under gravity with
// the contact law. The stages:
//   deposit      every batch inserted, with the deposition friction and softened contacts
//                (both the real law by default), until the last batch has landed and every
//                grain touches another or a wall;
//   soft quench  the real friction, the soft contacts, velocities damped, until the rms grain
//                speed is within 10 times the settle criterion (only with softened contacts);
//   stiffen      the stiffness raised geometrically to the real one over stiffen_time, damped;
//   quench       the real law, damped, until the rms grain speed is below the criterion;
//   relax        the real law undamped for preparation.relax_time: what the quenches held back
//                moves (its largest rms speed is reported);
//   settle       damped again until the rms grain speed is below the criterion: the bed handed on.
// Without a quench (preparation.quench_time = 0) the relax lasts until the rms grain speed is
// below the criterion, and nothing follows it.
// The law or time step of a chunk changes by building a new engine from the grains and their
// contacts (Engine::restore), which is also what a resume does, so a resumed preparation
// continues bit for bit.
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "core/particles.hpp"
#include "engine/engine.hpp"
#include "geometry/body.hpp"
#include "io/scenario.hpp"
#include "protocol/scenario_physics.hpp"
#include "protocol/pour.hpp"

namespace intrude {

// What one preparation engine runs: the contacts' softening, the friction and the time step.
struct PreparationPhase {
  double stiffness_factor = 1.0;
  double friction = 0.3;
  double timestep_s = 1e-6;
  bool operator==(const PreparationPhase&) const = default;
};

enum class RainStage : std::uint8_t { deposit = 0, stiffen = 1, quench = 2, relax = 3, settle = 4, soft_quench = 5 };
inline constexpr const char* kRainStageNames[] = {"rain", "stiffen", "quench", "relax", "settle", "soft quench"};

struct RainState {
  RainStage stage = RainStage::deposit;
  std::uint64_t batches = 0;     // inserted so far
  std::uint64_t deposit_chunks = 0;  // chunks of the deposit run so far
  double engine_start_s = 0.0;   // preparation time at which the current engine's clock read 0
  double stage_start_s = 0.0;    // preparation time at which the stage began
  PreparationPhase phase;        // what the current engine runs
  EnergyWatch energy;
  double relax_peak_rms_m_s = 0.0;  // the largest rms grain speed of the undamped relax
  std::vector<PreparationRow> log;
};

// Grains inserted by the end of batch k (batches 0..k), at the flux asked for.
std::size_t rain_count_through(const Scenario& scenario, std::uint64_t batch);
// The number of batches that insert the whole bed.
std::uint64_t rain_batch_count(const Scenario& scenario);

// Batch k: its grains (sizes and positions drawn from the seed and k alone), at rest or at
// rain_speed downward, their centres in the insertion layer above the bed expected after the
// earlier batches, none overlapping another or any grain of `existing`. Throws RunError if the
// layer is too full to place one.
std::vector<GrainInit> rain_batch(const Scenario& scenario, const Container& container, std::uint64_t batch,
                                  const Particles& existing);

// The phase the chunk that starts at `elapsed_s` of preparation runs in the state's stage.
PreparationPhase next_rain_phase(const Scenario& scenario, const RainState& state, double elapsed_s);

// An engine of the given phase from grains and their contacts; the clock starts at `step`.
template <class Law>
Engine<Law> rain_engine(const Scenario& scenario, const Container& container, std::vector<Body> bodies, Particles grains,
                        const SavedContacts<typename Law::History>& contacts, std::uint64_t step,
                        const PreparationPhase& phase);

// A fresh rain: the engine holding batch 0, and its state.
template <class Law>
std::pair<Engine<Law>, RainState> start_rain(const Scenario& scenario, const Container& container, std::vector<Body> bodies);

// Called at every boundary between chunks (1 ms of simulated time), with the state at the end
// of the chunk: the place for a checkpoint.
template <class Law>
using RainBoundary = std::function<void(const Engine<Law>& engine, const RainState& state)>;

// Runs the rain from `state` (a fresh one, or one restored from a checkpoint by rain_engine)
// until the bed has settled. Throws RunError past preparation.max_time or if the energy grows.
template <class Law>
SettledBed<Law> rain_and_settle(Engine<Law> engine, RainState state, const Scenario& scenario, const Container& container,
                                const std::function<void(const SettleProgress&)>& progress,
                                const RainBoundary<Law>& at_boundary);

}  // namespace intrude
