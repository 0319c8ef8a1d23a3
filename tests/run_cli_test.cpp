// `intrude run` input handling: bad scenarios and flags exit 2 naming the key, and a folder
// that already holds results is left alone without --force.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "run_executable.hpp"

namespace {

namespace fs = std::filesystem;

using intrude::test::Outcome;
Outcome intrude(const std::string& args) { return intrude::test::run_intrude(args); }

const std::string kScenario = std::string(INTRUDE_EXAMPLES_DIR) + "/quick.toml";

TEST(RunCli, BadOverridesExitTwoNamingTheKey) {
  const fs::path out = fs::temp_directory_path() / "intrude_run_bad";
  fs::remove_all(out);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--set grains.diamter=0.002", "grains.diamter"},
      {"--set grains.diameter=-1", "grains.diameter"},
      {"--set contact.friction=-0.3", "contact.friction"},
      {"--set intruder.diameter=0.5", "intruder.diameter"},
      {"--set intruder.max_depth=0.2", "intruder.max_depth"},
      {"--set intruder.speeds=[]", "intruder.speeds"},
      {"--set intruder.speeds=[0.0]", "intruder.speeds"},
      {"--set run.timestep=1e-4", "run.timestep"},
      {"--set gravity=\\\"high\\\"", "gravity"},
      {"--set contact.law=\\\"hertz-mindlin\\\"", "contact.young_modulus"},
      {"--set gravity", "--set"},
      {"--threads -1", "--threads"},
      {"--resume --force", "--resume"},
      {"--jobs 0", "--jobs"},
      {"--slurm-ranks 0 --slurm", "--slurm-ranks"},
      {"--slurm-ranks 2", "--slurm-ranks"},          // without --slurm
      {"--slurm-ranks 2 --slurm", "--slurm-ranks"},  // this build has no MPI (tests/mpi/ has the MPI build's)
      {"--virtual-ranks 0", "--virtual-ranks"},
  };
  for (const auto& [args, key] : cases) {
    SCOPED_TRACE(args);
    const Outcome o = intrude("run " + kScenario + " --out " + out.string() + " --quiet " + args);
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find(key), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
  }
  EXPECT_EQ(intrude("run /nonexistent.toml --quiet").exit_code, 2);
}

TEST(RunCli, ExistingResultsAreNotOverwrittenWithoutForce) {
  const fs::path out = fs::temp_directory_path() / "intrude_run_existing";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "summary.json") << "{\"keep\": true}\n";
  const Outcome o = intrude("run " + kScenario + " --out " + out.string() + " --quiet");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("--force"), std::string::npos) << o.err;
  std::ifstream in(out / "summary.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{\"keep\": true}\n");
  fs::remove_all(out);
}

}  // namespace

namespace {

TEST(RunCli, SlurmWritesAPrepareJobAndAnArrayOfSpeeds) {
  const fs::path out = fs::temp_directory_path() / "intrude_run_slurm";
  fs::remove_all(out);
  ASSERT_EQ(std::system((std::string(INTRUDE_EXECUTABLE) + " run " + kScenario + " --out " + out.string() +
                         " --slurm >/dev/null 2>&1").c_str()), 0);
  std::ifstream prepare(out / "slurm-prepare.sh"), speeds(out / "slurm-speeds.sh");
  const std::string p((std::istreambuf_iterator<char>(prepare)), {}), s((std::istreambuf_iterator<char>(speeds)), {});
  EXPECT_NE(p.find("--prepare-only"), std::string::npos) << p;
  EXPECT_NE(s.find("#SBATCH --array=0-3"), std::string::npos) << s;  // quick.toml has four speeds
  EXPECT_NE(s.find("--speed-index \"$SLURM_ARRAY_TASK_ID\""), std::string::npos) << s;
  EXPECT_FALSE(fs::exists(out / "bed.checkpoint"));  // nothing simulated
  fs::remove_all(out);
}

}  // namespace
