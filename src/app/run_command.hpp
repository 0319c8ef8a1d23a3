#pragma once
// Use case `intrude run`: prepare the bed, drive the intruder at every speed, write the outputs
// of CONTRACTS.md ("Run outputs").
#include <optional>
#include <string>
#include <vector>

namespace intrude {

class Exchange;

struct RunOptions {
  std::string scenario_path;
  std::optional<std::string> out_dir;  // default runs/<scenario stem>
  std::optional<int> threads;
  int jobs = 1;  // speeds run at once, each on threads / jobs threads
  std::vector<std::string> overrides;  // KEY=VALUE
  bool force = false;
  bool resume = false;
  bool quiet = false;
  bool prepare_only = false;        // stop after the bed is settled and saved
  std::optional<int> speed_index;   // run only this entry of intruder.speeds
  bool slurm = false;               // write Slurm scripts for the study instead of running it
  int slurm_ranks = 1;              // with slurm: the MPI ranks of each run's job (srun --ntasks)
  bool list = false;                // print the planned runs with their costs (CSV) and stop
  std::optional<double> grain_steps_per_s;  // --list's rate (default kDefaultGrainStepsPerSecond)
  int virtual_ranks = 1;            // hidden: the runs split over this many ranks as threads (tests)
};

// Throws InputError for bad input (nothing written), RunError for a failure while running.
// `ranks` (issue 30): the ranks of an MPI job, each calling this alike; rank 0 alone writes.
// Null: one rank, or options.virtual_ranks of them as threads of this process.
void run_study(const RunOptions& options, Exchange* ranks = nullptr);

}  // namespace intrude
