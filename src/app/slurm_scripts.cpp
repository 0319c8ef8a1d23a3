#include "app/slurm_scripts.hpp"

#include <cstdio>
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
  const std::string head = "#!/bin/bash\n#SBATCH --cpus-per-task=" + std::to_string(sc.threads > 0 ? sc.threads : 8) +
                           "\n#SBATCH --time=24:00:00\n";
  write_file_atomically((out / "slurm-prepare.sh").string(),
                        head + "#SBATCH --job-name=intrude-prepare\n" + exe + " run " + scenario + " --out " + dir +
                            " --resume --prepare-only --quiet --threads \"$SLURM_CPUS_PER_TASK\"" + sets + "\n");
  write_file_atomically((out / "slurm-speeds.sh").string(),
                        head + "#SBATCH --job-name=intrude-speeds\n#SBATCH --array=0-" +
                            std::to_string(plan_runs(sc).size() - 1) + "\n" + exe + " run " + scenario +
                            " --out " + dir + " --resume --quiet --speed-index \"$SLURM_ARRAY_TASK_ID\" --threads \"$SLURM_CPUS_PER_TASK\"" +
                            sets + "\n");
  std::printf("wrote %s/slurm-prepare.sh and slurm-speeds.sh; submit with\n"
              "  jid=$(sbatch --parsable %s/slurm-prepare.sh) && sbatch --dependency=afterok:$jid %s/slurm-speeds.sh\n",
              dir.c_str(), dir.c_str(), dir.c_str());
}

}  // namespace intrude
