#pragma once
// The stage loops' own state in a mid-run checkpoint's payload (io/run_checkpoint.hpp holds the
// grains, contacts and bodies around it): the lattice settle, the rain, and an intrusion with
// its in-situ probes. Each decoder throws InputError (key = the checkpoint's name) for a payload
// that is short, long or inconsistent. wall_s is the stage's wall time so far.
#include <string>

#include "protocol/analysis_probes.hpp"
#include "protocol/intrusion.hpp"
#include "protocol/pour.hpp"
#include "protocol/rain.hpp"
#include "protocol/stress_map.hpp"

namespace intrude {

std::string encode_settle_state(const SettleState& state, double wall_s);
SettleState decode_settle_state(const std::string& payload, const std::string& name, double& wall_s);

std::string encode_rain_state(const RainState& state, double wall_s);
RainState decode_rain_state(const std::string& payload, const std::string& name, double& wall_s);

// `stress`: a path plate's stress map (protocol/stress_map.hpp), or null; its state comes back
// as `stress_state` (empty without one), for the caller to restore once the probe is made.
std::string encode_intrusion_state(const IntrusionState& state, const StatisticsProbe& statistics, const FieldProbe& fields,
                                   const StressMapProbe* stress, double wall_s);
IntrusionState decode_intrusion_state(const std::string& payload, const std::string& name, StatisticsProbe& statistics,
                                      FieldProbe& fields, std::vector<double>& stress_state, double& wall_s);

}  // namespace intrude
