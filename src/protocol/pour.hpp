#pragma once
// Bed preparation by the lattice method: fill the container at once with a loose,
// non-overlapping random packing of polydisperse grains above the floor, let it fall and settle
// under gravity with the real contact law, and stop when the rms grain speed falls below the
// settle criterion. The parts every preparation shares: the container, the grain count and
// sizes, the bed's profile, the engine settings and the settle checks. The rain: rain.hpp.
#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include "core/particles.hpp"
#include "core/rng.hpp"
#include "engine/engine.hpp"
#include "geometry/body.hpp"
#include "core/domain.hpp"
#include "io/scenario.hpp"

namespace intrude {

struct Container {
  Domain domain;
  std::vector<Body> walls;  // the floor first, then side walls or the cylinder
};

Container make_container(const Scenario& scenario);

double cross_section_m2(const ContainerSpec& container);
// The mean volume of a grain (radii uniform over the polydisperse range), and the number of
// grains of a bed: guess_packing x cross-section x bed_height over that volume.
double mean_grain_volume_m3(const GrainSpec& grains);
std::size_t bed_grain_count(const Scenario& scenario);
double draw_grain_radius(const GrainSpec& grains, Rng& rng);
// m g d of a mean grain: the unit of the settle checks' energies.
double mean_grain_weight_times_diameter_J(const Scenario& scenario);

// Grains on a jittered cubic lattice at the scenario's insertion packing, radii drawn
// uniformly from the polydisperse range, in a random (seeded) order; all at rest.
Particles loose_fill(const Scenario& scenario, const Container& container);

struct BedProfile {
  double phi_bulk;     // packing fraction in the bulk (away from floor, walls and surface)
  double surface_z_m;  // height where the horizontally averaged packing falls to phi_bulk / 2
  double phi_bulk_uncertainty;  // standard error over one-diameter blocks of the bulk
};

// Packing-fraction profile in horizontal slices (exact sphere-slab volumes) over the given
// cross-section area; bulk from 3 mean diameters above the floor to 3 below the surface (the
// middle half of the bed if it is shallower than that).
BedProfile measure_bed(const Particles& p, double cross_section_m2, double mean_diameter_m);

// One row of DIR/preparation.csv: the state at the end of a chunk of the preparation.
struct PreparationRow {
  double time_s;
  std::uint8_t stage;  // the method's stage (docs/scenario.md)
  std::uint64_t n_grains;
  double rms_speed_m_s;
  double kinetic_energy_per_grain;  // translation and rotation, in m g d
  double stiffness_factor;          // of the contacts, against the real law
  double timestep_s;
};

struct SettleProgress {
  double time_s;
  double rms_speed_m_s;
  std::size_t n_grains;
  const char* stage;
};

// The engine settings of a scenario: time step, gravity, skin, threads, and the instability
// guards (overlap limit, the container the grains must stay in, the hint for messages).
EngineSettings engine_settings(const Scenario& scenario, const Container& container);
// The scenario's resting grains (run.rest_speed, run.rest_buffer), for an intrusion's engine.
RestSettings rest_settings(const Scenario& scenario);

// Runs n steps; with run.inject_nan_at_step inside them, grain 0's velocity becomes NaN after
// that step (a fault injected for tests of the instability guards).
template <class Law>
void run_steps(Engine<Law>& engine, std::uint64_t n, std::span<const ProbeSchedule> probes, std::uint64_t inject_nan_at_step);

// Kinetic energy growing without a driver. With the walls still and the intruder parked, the
// mechanical energy E = kinetic + gravitational + elastic (stored in the contacts) can only
// fall: every contact law here dissipates. E rising above its lowest value so far by more than
// a tolerance means the integrator is making energy. Tolerance: 5% of the largest kinetic
// energy seen (the velocity Verlet error oscillates with the contacts' energy, about
// (omega dt)^2/8 < 1.3% of it at dt = t_c/10) plus 1e-3 m g d per grain.
struct EnergyWatch {
  double min_energy_J = INFINITY;
  double peak_kinetic_J = 0.0;
  static constexpr double kRelative = 0.05;
  static constexpr double kPerGrain = 1e-3;  // m g d
};

// The grains' kinetic energy and their total mechanical energy (kinetic, gravitational and
// elastic), J.
template <class Law>
std::pair<double, double> kinetic_and_total_energy(const Engine<Law>& engine);
// Throws RunError when the total energy has risen above its lowest value so far by more than
// the watch's tolerance; otherwise records it.
template <class Law>
void watch_energy(const Engine<Law>& engine, EnergyWatch& watch, double energy_unit_J, double kinetic_J, double energy_J);
double rms_speed_m_s(const Particles& grains);

struct SettleState {
  double fall_time_s = 0.0;  // the loose fill's free-fall time: the bed is not settled before it
  EnergyWatch energy;
  std::vector<PreparationRow> log;
};

// The engine a pour starts from (the loose fill, all at rest) and the settle loop's state.
template <class Law>
Engine<Law> make_pour_engine(const Scenario& scenario, const Container& container, std::vector<Body> bodies);
template <class Law>
SettleState initial_settle_state(const Scenario& scenario, const Engine<Law>& engine);

// Called at every boundary between settle chunks (1 ms of simulated time), before the engine
// renews its lists there (see Engine::restore): the place for a checkpoint.
template <class Law>
using SettleBoundary = std::function<void(const Engine<Law>& engine, const SettleState& state)>;

// The settled bed is the whole engine, contact histories included, so that every run starts
// from the same state.
template <class Law>
struct SettledBed {
  Engine<Law> engine;
  BedProfile profile;
  double rms_speed_m_s = 0.0;  // at the end of the preparation
  double simulated_s = 0.0;    // the preparation's simulated time
  double relax_peak_rms_m_s = 0.0;  // rain: the largest rms grain speed of the undamped relax
  std::vector<PreparationRow> log;
};

// `bodies` are the container's walls followed by any bodies the later stages drive (parked
// out of reach while the bed settles). Throws RunError if the bed has not settled by
// preparation.max_time.
template <class Law>
SettledBed<Law> pour_and_settle(const Scenario& scenario, const Container& container, std::vector<Body> bodies,
                                const std::function<void(const SettleProgress&)>& progress);

// Settles `engine` from `state` (a fresh pour, or one restored from a checkpoint). Throws
// RunError if the bed has not settled by preparation.max_time or if the energy grows.
template <class Law>
SettledBed<Law> settle(Engine<Law> engine, SettleState state, const Scenario& scenario,
                       const std::function<void(const SettleProgress&)>& progress, const SettleBoundary<Law>& at_boundary);

}  // namespace intrude
