#include "app/slurm_scripts.hpp"

#include <algorithm>
#include <cstdio>
#include <thread>
#include <string>

#include "io/atomic_file.hpp"
#include "protocol/realizations.hpp"

namespace intrude {

namespace fs = std::filesystem;

void write_slurm_scripts(const RunOptions& o, const Scenario& sc, const fs::path& out) {
  const std::string exe = fs::absolute(fs::read_symlink("/proc/self/exe")).string();
  const std::string scenario = fs::absolute(o.scenario_path).string();
  const std::string dir = fs::absolute(out).string();
  std::string sets;
  for (const auto& s : o.overrides) sets += " --set '" + s + "'";
  // threads = 0 (all cores) asks for as many CPUs as this machine has: a count the cluster's
  // nodes can refuse is better edited than guessed (a fixed 8 never ran on a 2-CPU node).
  const unsigned cpus = sc.threads > 0 ? static_cast<unsigned>(sc.threads) : std::max(1u, std::thread::hardware_concurrency());
  const std::string head = "#!/bin/bash\n#SBATCH --cpus-per-task=" + std::to_string(cpus) + "\n#SBATCH --time=24:00:00\n";
  // A run over MPI ranks (docs/mpi-design.md): its job is that many tasks, started by srun
  // through PMIx, which Debian's Slurm and OpenMPI both have. The preparation is not split.
  const bool mpi = o.slurm_ranks > 1;
  const std::string run_head = mpi ? head + "#SBATCH --ntasks=" + std::to_string(o.slurm_ranks) + "\n" : head;
  const std::string launcher = mpi ? "srun --mpi=pmix " : "";
  write_file_atomically((out / "slurm-prepare.sh").string(),
                        head + "#SBATCH --job-name=intrude-prepare\n" + exe + " run " + scenario + " --out " + dir +
                            " --resume --prepare-only --quiet --threads \"${SLURM_CPUS_PER_TASK:-1}\"" + sets + "\n");
  write_file_atomically((out / "slurm-speeds.sh").string(),
                        run_head + "#SBATCH --job-name=intrude-speeds\n#SBATCH --array=0-" +
                            std::to_string(plan_runs(sc).size() - 1) + "\n" + launcher + exe + " run " + scenario +
                            " --out " + dir + " --resume --quiet --speed-index \"$SLURM_ARRAY_TASK_ID\" --threads \"${SLURM_CPUS_PER_TASK:-1}\"" +
                            sets + "\n");
  std::printf("wrote %s/slurm-prepare.sh and slurm-speeds.sh; submit with\n"
              "  jid=$(sbatch --parsable %s/slurm-prepare.sh) && sbatch --dependency=afterok:$jid %s/slurm-speeds.sh\n",
              dir.c_str(), dir.c_str(), dir.c_str());
}

}  // namespace intrude
