#pragma once
// `intrude run --slurm`: two Slurm scripts for the study in DIR. One job prepares the bed, then
// an array job runs one planned run (speed and realization) per task from the shared bed, each
// task resuming in the same folder with --speed-index.
#include <filesystem>

#include "app/run_command.hpp"
#include "io/scenario.hpp"

namespace intrude {

void write_slurm_scripts(const RunOptions& options, const Scenario& scenario, const std::filesystem::path& out);

}  // namespace intrude
