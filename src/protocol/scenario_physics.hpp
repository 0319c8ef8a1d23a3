#pragma once
// What a scenario implies for the run beyond its keys: the safe time steps (a tenth of the
// Hertz contact time at the fastest impact), the rain's batches and layer, the settle
// criterion; and the checks that need them, which the parser (io) cannot make because they
// need the contact law. load_scenario = parse_scenario + these checks: what every command uses.
#include <toml++/toml.h>

#include "io/scenario.hpp"

namespace intrude {

// The largest time step accepted: t_c/10 of the smallest grains at the fastest impact.
double max_safe_timestep_s(const Scenario& scenario);
// The fastest impact a grain contact sees: the intruder's largest speed, or a grain's fall
// (through the loose fill, or from the rain's insertion layer).
double fastest_impact_m_s(const Scenario& scenario);
// The settle criterion: rms grain speed, m/s.
double settled_speed_m_s(const Scenario& scenario);

// The preparation runs in chunks of this much simulated time (checks, checkpoints, insertions).
inline constexpr double kPreparationChunk_s = 1e-3;
// The rain's insertion layer is filled to this packing fraction by random sequential
// addition, which jams near 0.38: at about half of that a place is found in a few tries.
inline constexpr double kRainLayerPacking = 0.2;
// A batch of grains every period_s, their centres in a layer layer_m thick: the distance the
// top of a batch falls in one period, so that each batch leaves the layer before the next. A
// period is one chunk of the deposit (its checks and the list rebuild a batch needs): at least
// kRainMinPeriod_s, so that a chunk is long against those.
inline constexpr double kRainMinPeriod_s = 0.01;
struct RainGeometry {
  double period_s;
  double layer_m;
};
RainGeometry rain_geometry(const Scenario& scenario);
// The fastest impact of a raining grain on the bed: its fall from the top of the layer.
double rain_impact_speed_m_s(const Scenario& scenario);
// The time step while raining (preparation.timestep, by default the largest accepted: t_c/10
// of the smallest grains at the rain's impact with the softened contacts), and the one of the
// real law after it (t_c/10 at that impact with the real contacts; the intrusion then runs at
// run.timestep).
double preparation_timestep_s(const Scenario& scenario);
double max_safe_preparation_timestep_s(const Scenario& scenario);
double relaxation_timestep_s(const Scenario& scenario);

// Throws InputError naming the key whose value needs too small a time step or a taller
// container.
void check_scenario_physics(const Scenario& scenario);

// parse_scenario, then check_scenario_physics.
Scenario load_scenario(const toml::table& table);

}  // namespace intrude
