// The free-flight and constant-force modes end to end on tiny_run's bed: the energy balance
// closes, run.json and force.csv carry the new fields, a stopped run resumes to the same bytes,
// and bad keys exit 2 naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <tuple>

#include "io/bed_checkpoint.hpp"
#include "io/csv_table.hpp"
#include "kill_test_support.hpp"
#include "run_executable.hpp"
#include "contact/hertz_history.hpp"

namespace {

namespace fs = std::filesystem;
using intrude_test::Finished;
using intrude_test::run_intrude;
using intrude_test::slurp;

const std::vector<std::string> kFreeFlight{"--set", "intruder.mode=\"free-flight\"", "--set", "intruder.mass=0.002",
                                           "--set", "intruder.speeds=[0.6]",          "--set", "intruder.max_depth=0.0055"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class DynamicIntrusion : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("intrude_dynamic_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    bed_ = root_ / "bed";
    ASSERT_EQ(run_intrude({"--out", bed_.string(), "--prepare-only"}, root_ / "err").exit_code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static fs::path from_bed(const std::string& name) {
    const fs::path dir = root_ / name;
    fs::remove_all(dir);
    fs::copy(bed_, dir, fs::copy_options::recursive);
    return dir;
  }

  static inline fs::path root_, bed_;
};

TEST_F(DynamicIntrusion, FreeFlightEnergyBalanceClosesWithinOnePercent) {
  const fs::path dir = from_bed("free");
  const Finished f = run_intrude(with({"--out", dir.string(), "--resume"}, kFreeFlight), root_ / "err");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const nlohmann::json run = nlohmann::json::parse(slurp(dir / "v0.600" / "run.json"));
  EXPECT_EQ(run["mode"], "free-flight");
  ASSERT_TRUE(run["stopped"].get<bool>());
  ASSERT_TRUE(run["stop_time_s"].is_number());
  const double m = run["intruder_mass_kg"], g = run["gravity_m_s2"], v0 = run["v0_m_s"];
  const double z0 = run["surface_z_m"].get<double>() - run["start_tip_z_m"].get<double>(), zf = run["final_depth_m"];
  const double t_stop = run["start_time_s"].get<double>() + run["stop_time_s"].get<double>();
  // The work of the grains, sum of F_z dz over force.csv up to the stop, against what came in.
  const intrude::CsvTable t = intrude::CsvTable::read((dir / "v0.600" / "force.csv").string());
  const auto &time = t.column("time_s"), &depth = t.column("depth_m"), &force = t.column("force_z_N"), &speed = t.column("speed_m_s");
  double work = 0.0, previous = z0;
  for (std::size_t i = 0; i < t.rows() && time[i] <= t_stop + 1e-12; ++i) {
    work += force[i] * (depth[i] - previous);
    previous = depth[i];
  }
  const double energy_in = 0.5 * m * v0 * v0 + m * g * (zf - z0);
  EXPECT_NEAR(work, energy_in, 0.01 * energy_in);
  EXPECT_NEAR(speed[0], v0, 0.01 * v0);  // the row's speed is the intruder's, before contact
  EXPECT_GT(zf, 0.0);
  // The analysis writes the same balance and the fitted law.
  const nlohmann::json a = nlohmann::json::parse(slurp(dir / "analysis" / "summary.json"));
  EXPECT_LT(std::fabs(a["runs"][0]["energy_balance_error"].get<double>()), 0.01);
  EXPECT_TRUE(a["runs"][0]["katsuragi_durian"].is_object());
}

TEST_F(DynamicIntrusion, StoppedFreeFlightResumesToTheSameBytes) {
  const fs::path whole = from_bed("whole"), cut = from_bed("cut");
  ASSERT_EQ(run_intrude(with({"--out", whole.string(), "--resume"}, kFreeFlight), root_ / "err").exit_code, 0);
  const auto bed = intrude::read_bed_checkpoint<intrude::HertzHistoryLaw::History>((bed_ / "bed.checkpoint").string());
  const std::string nan_at = "run.inject_nan_at_step=" + std::to_string(bed.step + 2500);
  const std::vector<std::string> frequent{"--set", "run.checkpoint_interval=0.001"};
  Finished f = run_intrude(with(with({"--out", cut.string(), "--resume", "--set", nan_at}, kFreeFlight), frequent), root_ / "err");
  ASSERT_EQ(f.exit_code, 1) << f.err;
  ASSERT_TRUE(fs::exists(cut / "v0.600" / "run.checkpoint"));
  f = run_intrude(with(with({"--out", cut.string(), "--resume"}, kFreeFlight), frequent), root_ / "err");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(slurp(cut / "v0.600" / "force.csv"), slurp(whole / "v0.600" / "force.csv"));
}

// SIGKILL part way through a run, then --resume: the bytes of an uninterrupted run, in both
// dynamic modes.
TEST_F(DynamicIntrusion, KilledDynamicRunsResumeToTheSameBytes) {
  const std::vector<std::string> frequent{"--set", "run.checkpoint_interval=0.001"};
  const std::vector<std::string> constant_force{"--set", "intruder.mode=\"constant-force\"", "--set", "intruder.mass=0.002",
                                                "--set", "intruder.forces=[0.05]",            "--set", "intruder.max_depth=0.0055"};
  for (const auto& [name, sets, run_dir] : {std::tuple{"free", kFreeFlight, "v0.600"}, std::tuple{"force", constant_force, "f0.050"}}) {
    const fs::path whole = from_bed(std::string("killwhole_") + name), cut = from_bed(std::string("killcut_") + name);
    ASSERT_EQ(run_intrude(with({"--out", whole.string(), "--resume"}, sets), root_ / "err").exit_code, 0);
    const auto args = with(with({"--out", cut.string(), "--resume"}, sets), frequent);
    Finished f = run_intrude(args, root_ / "err", [&] { return fs::exists(cut / run_dir / "run.checkpoint"); });
    ASSERT_TRUE(f.killed) << name << ": " << f.err;
    f = run_intrude(args, root_ / "err");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    EXPECT_EQ(slurp(cut / run_dir / "force.csv"), slurp(whole / run_dir / "force.csv")) << name;
    EXPECT_EQ(slurp(cut / "analysis" / "penetration.csv"), slurp(whole / "analysis" / "penetration.csv")) << name;
  }
}

TEST_F(DynamicIntrusion, ConstantForceRunStopsDeeperUnderMoreLoad) {
  const fs::path dir = from_bed("force");
  const Finished f = run_intrude({"--out", dir.string(), "--resume", "--set", "intruder.mode=\"constant-force\"", "--set",
                                  "intruder.mass=0.002", "--set", "intruder.forces=[0.05, 0.1]", "--set", "intruder.max_depth=0.0055"},
                                 root_ / "err");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const nlohmann::json light = nlohmann::json::parse(slurp(dir / "f0.050" / "run.json"));
  const nlohmann::json heavy = nlohmann::json::parse(slurp(dir / "f0.100" / "run.json"));
  EXPECT_EQ(light["mode"], "constant-force");
  ASSERT_TRUE(light["stopped"].get<bool>() && heavy["stopped"].get<bool>());
  EXPECT_GT(heavy["final_depth_m"].get<double>(), light["final_depth_m"].get<double>());
  const nlohmann::json a = nlohmann::json::parse(slurp(dir / "analysis" / "summary.json"));
  for (const auto& r : a["runs"]) EXPECT_LT(std::fabs(r["energy_balance_error"].get<double>()), 0.01);
}

// export-lammps writes the free-flight case with the sphere as one more atom of its own size,
// density, start and speed (bench/compare-impact runs it); the cases it cannot write exit 2.
TEST_F(DynamicIntrusion, ExportLammpsWritesTheFreeSphereAsAnAtom) {
  const std::string scenario = std::string(INTRUDE_TEST_DATA_DIR) + "/tiny_run.toml";
  const std::string sphere =
      " --set 'intruder.mode=\"free-flight\"' --set 'intruder.shape=\"sphere\"' --set intruder.diameter=0.006"
      " --set intruder.density=7800 --set intruder.max_depth=0.0055";
  const fs::path out = root_ / "lammps";
  auto o = intrude::test::run_intrude("export-lammps " + scenario + " " + bed_.string() + " --out " + out.string() +
                                      " --speed 2" + sphere + " --set intruder.guided=false");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::string script = slurp(out / "in.intrude");
  for (const char* line : {"read_data bed.data extra/atom/types 1", "create_atoms 2 single 0 0 ${zc0} units box",
                           "velocity ball set 0 0 -${v0} units box", " multi\ncomm_modify mode multi vel yes", "variable v0 index 2\n",
                           "fix halt all halt 1000 v_speed < ${vstop}"}) {
    EXPECT_NE(script.find(line), std::string::npos) << line;
  }
  // The density that gives the intruder's mass: 7800 kg/m^3.
  EXPECT_NE(script.find("set type 2 diameter 0.0060000000000000001 density 7800"), std::string::npos) << script;
  o = intrude::test::run_intrude("export-lammps " + scenario + " " + bed_.string() + " --out " + out.string() + " --speed 2" + sphere);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("intruder.shape"), std::string::npos) << o.err;
  o = intrude::test::run_intrude("export-lammps " + scenario + " " + bed_.string() + " --out " + out.string() +
                                 " --speed 2 --set 'intruder.mode=\"constant-force\"' --set intruder.mass=0.01 --set 'intruder.forces=[1]'");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("intruder.mode"), std::string::npos) << o.err;
}

struct BadKey {
  const char* name;
  std::vector<std::string> sets;
  const char* key;
};

class DynamicBadKeys : public ::testing::TestWithParam<BadKey> {};

TEST_P(DynamicBadKeys, ExitTwoNamingTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("intrude_dynamic_bad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::vector<std::string> args{"--out", dir.string()};
  for (const std::string& s : GetParam().sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  const fs::path err = fs::temp_directory_path() / ("intrude_dynamic_bad_" + std::to_string(::getpid()) + ".err");
  const Finished f = run_intrude(args, err);
  fs::remove(err);
  EXPECT_EQ(f.exit_code, 2) << f.err;
  EXPECT_NE(f.err.find(GetParam().key), std::string::npos) << f.err;
  EXPECT_FALSE(fs::exists(dir)) << "a refused scenario wrote its folder";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DynamicBadKeys,
    ::testing::Values(BadKey{"unknown_mode", {"intruder.mode=\"free-fall\""}, "intruder.mode"},
                      BadKey{"no_mass", {"intruder.mode=\"free-flight\""}, "intruder.mass"},
                      BadKey{"density_of_a_rod", {"intruder.mode=\"free-flight\"", "intruder.density=7800"}, "intruder.density"},
                      BadKey{"mass_and_density",
                             {"intruder.mode=\"free-flight\"", "intruder.shape=\"sphere\"", "intruder.mass=0.1", "intruder.density=7800"},
                             "intruder.density"},
                      BadKey{"free_rod", {"intruder.mode=\"free-flight\"", "intruder.mass=0.1", "intruder.guided=false"}, "intruder.guided"},
                      BadKey{"no_forces", {"intruder.mode=\"constant-force\"", "intruder.mass=0.1"}, "intruder.forces"},
                      BadKey{"negative_force", {"intruder.mode=\"constant-force\"", "intruder.mass=0.1", "intruder.forces=[-1]"}, "intruder.forces"},
                      BadKey{"forces_in_free_flight", {"intruder.mode=\"free-flight\"", "intruder.mass=0.1", "intruder.forces=[1]"}, "intruder.forces"},
                      BadKey{"mass_at_constant_speed", {"intruder.mass=0.1"}, "intruder.mass"},
                      BadKey{"zero_max_time", {"intruder.mode=\"free-flight\"", "intruder.mass=0.1", "intruder.max_time=0"}, "intruder.max_time"},
                      BadKey{"huge_max_time", {"intruder.mode=\"free-flight\"", "intruder.mass=0.1", "intruder.max_time=1e300"}, "intruder.max_time"},
                      BadKey{"rows_longer_than_the_run",
                             {"intruder.mode=\"free-flight\"", "intruder.mass=0.1", "intruder.max_time=0.01", "intruder.sample_interval=0.1"},
                             "intruder.sample_interval"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
