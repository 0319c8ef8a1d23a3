#pragma once
// What a checkpoint must match, as text: the scenario's keys that shape a trajectory.
//   bed  the preparation and the settled bed: every key but the threads, the intruder's runs
//        (speeds, depths, start gap, realizations), the sampling, the whole [analysis] table,
//        run.timestep for a rained bed (the rain runs its own time steps), and the keys that
//        cannot change a trajectory (checkpoint intervals, guards, fault injection);
//   run  a speed's intrusion: all of those but the intruder's, the sampling and the analysis.
// A bed read from a file stands in by its content (FNV-1a of its bytes), not by its name.
#include <string>

#include <toml++/toml.h>

#include "io/scenario.hpp"

namespace intrude {

struct StudyFingerprints {
  std::string bed, run;
};

// Throws InputError (preparation.bed_file) if the bed file cannot be read.
StudyFingerprints study_fingerprints(const toml::table& table, const Scenario& scenario);

}  // namespace intrude
