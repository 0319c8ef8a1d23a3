#pragma once
// Use case `intrude export-lammps`: a settled bed of a study folder as a LAMMPS data file plus
// an input script that drives the same rod at the same speed with the same law, time step and
// skin, so the two codes can be run side by side (bench/compare-lammps).
#include <optional>
#include <string>
#include <vector>

namespace intrude {

struct ExportLammpsOptions {
  std::string scenario_path;           // the scenario that made the bed
  std::vector<std::string> overrides;  // --set KEY=VALUE, as given to intrude run
  std::string study_dir;               // holds bed.checkpoint and bed.json
  std::optional<std::string> out_dir;  // default STUDY/lammps
  double v0_m_s = 1.0;
};

// Writes OUT/bed.data and OUT/in.intrude; throws InputError for bad input.
void export_lammps(const ExportLammpsOptions& options);

}  // namespace intrude
