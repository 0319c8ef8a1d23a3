// The path mode end to end (intrude run on tests/data/tiny_path.toml): a plate pushed down,
// then dragged sideways while it turns. Its reference point in every force.csv row is where
// the table's velocity, integrated by hand here, puts it; its velocity columns are the
// table's; its orientation is the angle turned; a stopped run resumes to the same bytes; and
// every malformed path is refused with exit 2 naming the key or the file and the row.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "contact/hertz_history.hpp"
#include "io/bed_checkpoint.hpp"
#include "io/csv_table.hpp"
#include "resume_support.hpp"
#include "run_executable.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

const std::string kScenario = std::string(INTRUDE_TEST_DATA_DIR) + "/tiny_path.toml";

// Written whole under a name of this process, then renamed: the cases' files are written when
// the test program starts, and ctest -j runs several of its processes at once, so a case must
// never read another process's half-written file.
std::string write_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  const fs::path partial = p.string() + "." + std::to_string(::getpid());
  std::ofstream(partial) << text;
  fs::rename(partial, p);
  return p.string();
}

// tiny_path.toml's bed with another [intruder] table.
std::string scenario_with(const std::string& name, const std::string& intruder) {
  return write_file("intrude_path_" + name + ".toml",
                    "seed = 5\nthreads = 2\n[container]\nlength_x = 0.02\nlength_y = 0.02\nheight = 0.05\n[preparation]\n"
                    "bed_height = 0.012\n[run]\ntimestep = 1.5e-6\n[analysis]\nreport = false\n[intruder]\n" + intruder);
}

const std::string kPlateShape = "shape = \"plate\"\nlength = 0.007\nwidth = 0.005\nthickness = 0.002\n";
const std::string kPlate = kPlateShape + "mode = \"path\"\n";

fs::path run_path(const std::string& name, const std::string& sets = "") {
  const fs::path out = fs::temp_directory_path() / ("intrude_path_run_" + name);
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude("run " + kScenario + " --quiet --out " + out.string() + " " + sets);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  return out;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// tiny_path.toml's table integrated by hand: v_z = -0.5 m/s to 6 ms; then linear to
// v = (0.3, 0, 0) at 6.2 ms; then 0.3 m/s along x to 12 ms, omega_y rising from 0 to 20 rad/s.
struct Expected {
  double x, z, vx, vz, turned;
};
Expected by_hand(double t) {
  const double t1 = 0.006, t2 = 0.0062, t3 = 0.012;
  if (t <= t1) return {0.0, -0.5 * t, 0.0, -0.5, 0.0};
  if (t <= t2) {
    const double s = t - t1, f = s / (t2 - t1);
    return {0.5 * 0.3 * s * f, -0.5 * t1 - 0.5 * s * (1.0 - 0.5 * f), 0.3 * f, -0.5 * (1.0 - f), 0.0};
  }
  const double s = t - t2;
  const double w_slope = 20.0 / (t3 - t2);
  return {0.5 * 0.3 * (t2 - t1) + 0.3 * s, -0.5 * t1 - 0.5 * 0.5 * (t2 - t1), 0.3, 0.0, 0.5 * w_slope * s * s};
}

TEST(PathRun, RowsFollowTheTable) {
  const fs::path out = run_path("follow");
  const fs::path force = out / "path" / "force.csv";
  ASSERT_TRUE(fs::exists(force));
  const nlohmann::json run = read_json(out / "path" / "run.json");
  EXPECT_EQ(run["mode"], "path");
  ASSERT_EQ(run["path"].size(), 4u);
  const double start = run["start_time_s"].get<double>();
  const CsvTable t = CsvTable::read(force.string());
  ASSERT_GE(t.rows(), 119u);  // 12 ms at one row per 0.1 ms
  const auto& time = t.column("time_s");
  const auto& x = t.column("x_m");
  const auto& y = t.column("y_m");
  const auto& z = t.column("z_m");
  // The first row's centre, less the hand-integrated travel to it, is the start.
  const double z0 = z[0] - by_hand(time[0] - start).z;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const Expected e = by_hand(time[i] - start);
    EXPECT_NEAR(x[i], e.x, 1e-11) << "row " << i;  // force.csv prints 12 digits
    EXPECT_EQ(y[i], 0.0);
    EXPECT_NEAR(z[i] - z0, e.z, 1e-11) << "row " << i;
    EXPECT_NEAR(t.column("v_x_m_s")[i], e.vx, 1e-8) << "row " << i;
    EXPECT_NEAR(t.column("v_z_m_s")[i], e.vz, 1e-8) << "row " << i;
    // Turned about y by the angle theta: q = (cos theta/2, 0, sin theta/2, 0). The engine
    // turns by the mid-step angular velocity, exact for a linear ramp.
    EXPECT_NEAR(2.0 * std::atan2(t.column("q_y")[i], t.column("q_w")[i]), e.turned, 1e-9) << "row " << i;
  }
  // It went down into the bed and was dragged at depth: the drag on it points against +x.
  const nlohmann::json analysis = read_json(out / "analysis" / "summary.json");
  ASSERT_EQ(analysis["runs"][0]["segments"].size(), 3u);
  const nlohmann::json& drag = analysis["runs"][0]["segments"][2];
  EXPECT_TRUE(drag["constant_velocity"].get<bool>());
  EXPECT_LT(drag["whole"]["mean_force_N"][0].get<double>(), 0.0);
  EXPECT_GT(drag["whole"]["mean_depth_m"].get<double>(), 0.0);
  EXPECT_LT(drag["steady"]["rows"].get<int>(), drag["whole"]["rows"].get<int>());
  EXPECT_FALSE(analysis["runs"][0]["segments"][1]["constant_velocity"].get<bool>());
  fs::remove_all(out);
}

TEST(PathRun, InterruptedRunResumesToTheSameBytes) {
  const std::string sets = "--set run.checkpoint_interval=0.001 ";
  const fs::path whole = run_path("resume_whole", sets);
  const auto bed = read_bed_checkpoint<HertzHistoryLaw::History>((whole / "bed.checkpoint").string());
  const fs::path cut = fs::temp_directory_path() / "intrude_path_run_resume_cut";
  fs::remove_all(cut);
  const std::string args = "run " + kScenario + " --quiet --resume --out " + cut.string() + " " + sets;
  // Stopped in the turning drag, after checkpoints: 7,000 steps is 10.5 ms.
  test::expect_resumed_bytes(args, bed.step, 7000, cut, whole, "path", {"force.csv", "stress_map.csv"});
  fs::remove_all(whole);
  fs::remove_all(cut);
}

// The stress map, one line per segment and patch, is the same bytes for 1 and 2 threads; its
// patches sum, in the steady half of the drag, to a force of the sign the plate-level mean has.
TEST(PathRun, StressMapIsTheSameForAnyThreadCount) {
  const fs::path one = run_path("stress_1", "--threads 1");
  const fs::path two = run_path("stress_2", "--threads 2");
  ASSERT_TRUE(fs::exists(one / "path" / "stress_map.csv"));
  EXPECT_EQ(slurp(one / "path" / "stress_map.csv"), slurp(two / "path" / "stress_map.csv"));
  EXPECT_TRUE(fs::exists(one / "path" / "stress.pvd"));
  EXPECT_TRUE(fs::exists(one / "path" / "stress_w2.vtu"));
  const CsvTable t = CsvTable::read((one / "path" / "stress_map.csv").string());
  std::vector<double> fx(3, 0.0);
  for (std::size_t i = 0; i < t.rows(); ++i) fx[static_cast<std::size_t>(t.column("segment")[i])] += t.column("force_x_N")[i];
  EXPECT_LT(fx[2], 0.0);  // dragged along +x, held back
  fs::remove_all(one);
  fs::remove_all(two);
}

// A rod and a sphere on a path write their stress maps too (geometry/solid_patches.hpp): pushed
// down, the grains push their patches up; dragged along +x, they hold them back.
TEST(PathRun, RodAndSphereWriteAStressMap) {
  for (const std::string shape : {"rod", "sphere"}) {
    const fs::path out = fs::temp_directory_path() / ("intrude_path_run_stress_" + shape);
    fs::remove_all(out);
    const std::string intruder = "shape = \"" + shape + "\"\ndiameter = 0.006\nmode = \"path\"\n"
                                 "path = [[0.0, 0.0, 0.0, -0.5], [0.006, 0.0, 0.0, -0.5], [0.0062, 0.3, 0.0, 0.0], [0.012, 0.3, 0.0, 0.0]]\n";
    const test::Outcome o = test::run_intrude("run " + scenario_with("stress_" + shape, intruder) + " --quiet --out " + out.string());
    ASSERT_EQ(o.exit_code, 0) << shape << ": " << o.err;
    ASSERT_TRUE(fs::exists(out / "path" / "stress_map.csv")) << shape;
    EXPECT_TRUE(fs::exists(out / "path" / "stress_w2.vtu")) << shape;
    const CsvTable t = CsvTable::read((out / "path" / "stress_map.csv").string());
    std::vector<double> fx(3, 0.0), fz(3, 0.0);
    for (std::size_t i = 0; i < t.rows(); ++i) {
      const auto segment = static_cast<std::size_t>(t.column("segment")[i]);
      fx[segment] += t.column("force_x_N")[i];
      fz[segment] += t.column("force_z_N")[i];
    }
    EXPECT_GT(fz[0], 0.0) << shape;  // pushed down
    EXPECT_LT(fx[2], 0.0) << shape;  // dragged along +x
    fs::remove_all(out);
  }
}

TEST(PathRun, ConstantVelocityKeysAreATwoRowPath) {
  auto run = [](const std::string& name, const std::string& motion) {
    const fs::path out = fs::temp_directory_path() / ("intrude_path_run_" + name);
    fs::remove_all(out);
    const test::Outcome o = test::run_intrude("run " + scenario_with(name, kPlate + motion) + " --quiet --out " + out.string());
    EXPECT_EQ(o.exit_code, 0) << o.err;
    return out;
  };
  const fs::path a = run("two_rows", "path = [[0.0, 0.0, 0.0, -0.4], [0.005, 0.0, 0.0, -0.4]]\n");
  const fs::path b = run("constant", "velocity = [0.0, 0.0, -0.4]\nduration = 0.005\n");
  EXPECT_EQ(slurp(a / "path" / "force.csv"), slurp(b / "path" / "force.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

// A constant spin beside the speeds (CONTRACTS.md's angular_velocity): a rod driven down at
// 1 m/s while turning at 50 rad/s about its axis. The grains' friction opposes the turning:
// the torque on the rod about z is against the spin once it is in the bed; its angular
// velocity column is the spin; its axis stays vertical (a rod's orientation does not turn).
TEST(PathRun, SpinningRodFeelsATorqueAgainstItsSpin) {
  const fs::path out = fs::temp_directory_path() / "intrude_path_run_spin";
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude("run " + scenario_with("spin", "diameter = 0.006\nspeeds = [1.0]\nmax_depth = 0.004\n"
                                                                            "angular_velocity = [0.0, 0.0, 50.0]\n") +
                                            " --quiet --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const CsvTable t = CsvTable::read((out / "v1.000" / "force.csv").string());
  double torque_in_bed = 0.0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    EXPECT_EQ(t.column("omega_z_rad_s")[i], 50.0);
    EXPECT_EQ(t.column("q_w")[i], 1.0);
    if (t.column("depth_m")[i] > 0.002) torque_in_bed += t.column("torque_z_Nm")[i];
  }
  EXPECT_LT(torque_in_bed, 0.0);
  const nlohmann::json run = read_json(out / "v1.000" / "run.json");
  EXPECT_EQ(run["angular_velocity_rad_s"][2], 50.0);
  fs::remove_all(out);
}

// A plate driven straight down while spinning about z: its orientation after t is the turn
// w t about z, q = (cos(w t / 2), 0, 0, sin(w t / 2)); Rodrigues at a constant rate is exact.
TEST(PathRun, SpinningPlateTurnsByTheAngleOfItsSpin) {
  const fs::path out = fs::temp_directory_path() / "intrude_path_run_plate_spin";
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude(
      "run " + scenario_with("plate_spin", kPlateShape + "speeds = [1.0]\nmax_depth = 0.003\nangular_velocity = [0.0, 0.0, 100.0]\n") +
      " --quiet --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const CsvTable t = CsvTable::read((out / "v1.000" / "force.csv").string());
  const nlohmann::json run = read_json(out / "v1.000" / "run.json");
  const auto& time = t.column("time_s");
  const double start = run["start_time_s"].get<double>();
  ASSERT_GT(t.rows(), 5u);
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const double angle = 100.0 * (time[i] - start);
    EXPECT_NEAR(2.0 * std::atan2(t.column("q_z")[i], t.column("q_w")[i]), angle, 1e-9) << "row " << i;
    EXPECT_NEAR(t.column("q_x")[i], 0.0, 1e-12);
  }
  fs::remove_all(out);
}

// A rod tilted by 30 degrees (its top leaning towards +x) pushed straight down: its bottom
// centre stays on the z axis, its lowest point (a rim point of the bottom disk) r sin 30 below
// that centre in every row; its orientation in force.csv is the turn of 30 degrees about y,
// q = (cos 15, 0, sin 15, 0); it has no in-situ analysis (the probes follow a vertical axis).
TEST(PathRun, TiltedRodLeansAsGiven) {
  const fs::path out = fs::temp_directory_path() / "intrude_path_run_tilted";
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude(
      "run " + scenario_with("tilted", "diameter = 0.004\nspeeds = [1.0]\nmax_depth = 0.003\ntilt_deg = 30.0\n") + " --quiet --out " +
      out.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const CsvTable t = CsvTable::read((out / "v1.000" / "force.csv").string());
  ASSERT_GT(t.rows(), 10u);
  const double c15 = std::cos(M_PI / 12.0), s15 = std::sin(M_PI / 12.0);
  for (std::size_t i = 0; i < t.rows(); ++i) {
    EXPECT_NEAR(t.column("z_m")[i] - t.column("tip_z_m")[i], 0.002 * 0.5, 1e-8) << "row " << i;
    EXPECT_EQ(t.column("x_m")[i], 0.0);
    EXPECT_NEAR(t.column("q_w")[i], c15, 1e-12);
    EXPECT_NEAR(t.column("q_y")[i], s15, 1e-12);
  }
  const nlohmann::json run = read_json(out / "v1.000" / "run.json");
  EXPECT_EQ(run["tilt_deg"], 30.0);
  const nlohmann::json summary = read_json(out / "summary.json");
  EXPECT_EQ(summary["in_situ_analysis"], false);
  fs::remove_all(out);
}

struct Refusal {
  const char* name;
  std::string intruder;  // the [intruder] table
  const char* names;     // the key or file the message must name
  const char* says;      // and a part of what it says is allowed
};

class PathRefusal : public ::testing::TestWithParam<Refusal> {};

TEST_P(PathRefusal, ExitsTwoNamingTheKey) {
  const Refusal& r = GetParam();
  const fs::path out = fs::temp_directory_path() / (std::string("intrude_path_refusal_") + r.name);
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude("run " + scenario_with(r.name, r.intruder) + " --quiet --out " + out.string());
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find(r.names), std::string::npos) << o.err;
  EXPECT_NE(o.err.find(r.says), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  fs::remove_all(out);
}

const std::string kDown = "path = [[0.0, 0, 0, -0.5], [0.004, 0, 0, -0.5]]\n";

INSTANTIATE_TEST_SUITE_P(
    Paths, PathRefusal,
    ::testing::Values(
        Refusal{"backwards", kPlate + "path = [[0.0, 0, 0, -0.5], [0.004, 0, 0, -0.5], [0.003, 0, 0, -0.5]]\n", "intruder.path",
                "row 3: time 0.003 s after 0.004 s"},
        Refusal{"late_start", kPlate + "path = [[0.001, 0, 0, -0.5], [0.004, 0, 0, -0.5]]\n", "intruder.path", "first row's time must be 0"},
        Refusal{"short_row", kPlate + "path = [[0.0, 0, 0], [0.004, 0, 0, -0.5]]\n", "intruder.path", "row 1: 3 numbers"},
        Refusal{"one_row", kPlate + "path = [[0.0, 0, 0, -0.5]]\n", "intruder.path", "at least two rows"},
        Refusal{"not_rows", kPlate + "path = [0.0, 0, 0, -0.5]\n", "intruder.path", "array of rows of numbers"},
        Refusal{"still", kPlate + "path = [[0.0, 0, 0, 0], [0.004, 0, 0, 0]]\n", "intruder.path", "every velocity is 0"},
        Refusal{"too_far", kPlate + "path = [[0.0, 0.5, 0, -0.2], [0.02, 0.5, 0, -0.2]]\n", "intruder.path", "the container allows"},
        Refusal{"too_deep", kPlate + "path = [[0.0, 0, 0, -1.0], [0.02, 0, 0, -1.0]]\n", "intruder.path", "3 grain diameters above the floor"},
        Refusal{"speeds_too", kPlate + kDown + "speeds = [1.0]\n", "intruder.speeds", "is not read in path mode"},
        Refusal{"two_ways", kPlate + kDown + "velocity = [0, 0, -1]\nduration = 0.01\n", "intruder.path", "exactly one of"},
        Refusal{"none", kPlate, "intruder.path", "(missing)"},
        Refusal{"no_duration", kPlate + "velocity = [0, 0, -1]\n", "intruder.duration", "needs intruder.duration"},
        Refusal{"interval", kPlate + kDown + "sample_interval = 0.5\n", "intruder.sample_interval", "at most the path's duration"},
        Refusal{"cone", "shape = \"cone\"\nmode = \"path\"\n" + kDown, "intruder.mode", "a rod, a sphere or a plate"},
        Refusal{"rod_tumbles", "mode = \"path\"\ndiameter = 0.006\npath = [[0.0, 0, 0, -0.5, 1.0, 0, 0], [0.004, 0, 0, -0.5, 1.0, 0, 0]]\n",
                "intruder.path", "turns about its own axis (z) only"},
        Refusal{"rod_spin_tumbles", "diameter = 0.006\nspeeds = [1.0]\nmax_depth = 0.004\nangular_velocity = [1.0, 0.0, 0.0]\n",
                "intruder.angular_velocity", "turns about its own axis (z) only"},
        Refusal{"free_spin", "diameter = 0.006\nmode = \"free-flight\"\nspeeds = [1.0]\nmass = 0.01\nangular_velocity = [0, 0, 1]\n",
                "intruder.angular_velocity", "is for intruder.mode"},
        Refusal{"tilted_plate", kPlateShape + "speeds = [1.0]\nmax_depth = 0.003\ntilt_deg = 10.0\n", "intruder.tilt_deg", "rod\" only"},
        Refusal{"tilt_range", "diameter = 0.004\nspeeds = [1.0]\nmax_depth = 0.003\ntilt_deg = 75.0\n", "intruder.tilt_deg", "[-60, 60]"},
        Refusal{"tilt_lean", "diameter = 0.004\nspeeds = [1.0]\nmax_depth = 0.005\ntilt_deg = 60.0\n", "intruder.tilt_deg", "the container allows"},
        Refusal{"tilt_spin", "diameter = 0.004\nspeeds = [1.0]\nmax_depth = 0.003\ntilt_deg = 20.0\nangular_velocity = [0, 0, 5]\n",
                "intruder.angular_velocity", "a tilted rod does not spin"},
        Refusal{"path_elsewhere", "diameter = 0.006\nspeeds = [1.0]\nmax_depth = 0.004\n" + kDown, "intruder.path",
                "is for intruder.mode = \"path\" only"},
        Refusal{"missing_file", kPlate + "trajectory_file = \"/nonexistent/motion.csv\"\n", "/nonexistent/motion.csv", "must exist"},
        Refusal{"nan_in_file",
                kPlate + "trajectory_file = \"" +
                    write_file("intrude_path_nan.csv", "time_s,vx,vy,vz\n0,0,0,-0.5\n0.004,nan,0,-0.5\n") + "\"\n",
                "intrude_path_nan.csv", "row 2: nan"},
        Refusal{"column_missing",
                kPlate + "trajectory_file = \"" + write_file("intrude_path_nocol.csv", "time_s,vx,vz\n0,0,-0.5\n0.004,0,-0.5\n") +
                    "\"\n",
                "intrude_path_nocol.csv", "vy"}),
    [](const ::testing::TestParamInfo<Refusal>& case_info) { return std::string(case_info.param.name); });

// A path from a CSV file (named relative to the scenario, without mode = "path": a trajectory
// file makes one) gives the same bytes as the same rows inline.
TEST(PathRun, FileAndInlineTableAreTheSameRun) {
  const std::string file = write_file("intrude_path_table.csv", "time_s,vx,vy,vz\n0,0,0,-0.4\n0.003,0.1,0,-0.2\n0.005,0.1,0,0\n");
  auto run = [](const std::string& name, const std::string& motion) {
    const fs::path out = fs::temp_directory_path() / ("intrude_path_run_" + name);
    fs::remove_all(out);
    const test::Outcome o = test::run_intrude("run " + scenario_with(name, kPlateShape + motion) + " --quiet --out " + out.string());
    EXPECT_EQ(o.exit_code, 0) << o.err;
    return out;
  };
  // Named relative to the scenario's folder (both are in the temporary folder).
  const fs::path a = run("from_file", "trajectory_file = \"" + fs::path(file).filename().string() + "\"\n");
  const fs::path b = run("inline", "mode = \"path\"\npath = [[0, 0, 0, -0.4], [0.003, 0.1, 0, -0.2], [0.005, 0.1, 0, 0]]\n");
  EXPECT_EQ(slurp(a / "path" / "force.csv"), slurp(b / "path" / "force.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

// intrude fit --rft on a path study: a flat plate pushed down 5.5 mm, then dragged edgewise
// along +x at depth. Two samples in Li's angles: (0, 90) and (0, 0). The signs are physics:
// pushed down, the grains push the plate up (alpha_z > 0); dragged, they hold it back
// (alpha_x > 0 in Li's frame, whose x points against the motion). Two samples cannot fix nine
// coefficients, and the model says so.
TEST(RftFitCommand, FitsPathStudiesOfPlates) {
  const fs::path out = fs::temp_directory_path() / "intrude_rft_fit_study";
  fs::remove_all(out);
  test::Outcome o = test::run_intrude(
      "run " + scenario_with("rft", kPlate + "path = [[0.0, 0, 0, -0.5], [0.011, 0, 0, -0.5], [0.0111, 0.3, 0, 0], [0.017, 0.3, 0, 0]]\n") +
      " --quiet --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  o = test::run_intrude("fit --rft " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const nlohmann::json model = read_json(out / "rft_model.json");
  EXPECT_EQ(model["kind"], "rft");
  ASSERT_EQ(model["samples"].size(), 2u);
  const nlohmann::json& down = model["samples"][0];
  const nlohmann::json& drag = model["samples"][1];
  EXPECT_DOUBLE_EQ(down["gamma_deg"].get<double>(), 90.0);
  EXPECT_DOUBLE_EQ(drag["gamma_deg"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(down["beta_deg"].get<double>(), 0.0);
  EXPECT_GT(down["alpha_z_n_m3"].get<double>(), 0.0);
  EXPECT_GT(drag["alpha_x_n_m3"].get<double>(), 0.0);
  EXPECT_FALSE(model["warnings"].empty());
  EXPECT_EQ(model["against_li_generic"].size(), 7u);
  EXPECT_FALSE(model.contains("zeta_from_rod"));
  // --rod-study: zeta = 4 alpha mu rho_g g / pi from a rod study's alpha (by hand: alpha = 35,
  // mu = 0.3, rho_g = 3000, g = 9.81: 393,450 N/m^3), beside the plates' own zeta.
  const fs::path rod = fs::temp_directory_path() / "intrude_rft_fit_rod_alpha";
  fs::create_directories(rod / "analysis");
  std::ofstream(rod / "analysis" / "summary.json")
      << R"({"alpha": {"value": 35.0, "uncertainty": 2.0}, "inputs": {"friction": 0.3, "grain_density_kg_m3": 3000.0, "gravity_m_s2": 9.81}})";
  o = test::run_intrude("fit --rft " + out.string() + " --rod-study " + rod.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const nlohmann::json with_rod = read_json(out / "rft_model.json");
  EXPECT_NEAR(with_rod["zeta_from_rod"]["zeta_n_m3"].get<double>(), 393450.118, 1e-3);
  EXPECT_NEAR(with_rod["zeta_from_rod"]["zeta_uncertainty_n_m3"].get<double>(), 393450.118 * 2.0 / 35.0, 1e-3);
  EXPECT_DOUBLE_EQ(with_rod["zeta_from_rod"]["plates_over_rod"].get<double>(),
                   with_rod["zeta_n_m3"].get<double>() / with_rod["zeta_from_rod"]["zeta_n_m3"].get<double>());
  // A rod study whose alpha is pending, and --rod-study without --rft: exit 2 naming it.
  std::ofstream(rod / "analysis" / "summary.json") << R"({"alpha": {"pending": true}, "inputs": {}})";
  o = test::run_intrude("fit --rft " + out.string() + " --rod-study " + rod.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("--rod-study"), std::string::npos) << o.err;
  o = test::run_intrude("fit " + out.string() + " --rod-study " + rod.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("--rod-study"), std::string::npos) << o.err;
  fs::remove_all(rod);
  fs::remove_all(out);
}

// DRFT's term: a vertical plate (Li's beta = -90) dragged sideways at 0.1 and 0.4 m/s at the
// same depth gives one (beta, gamma) at two speeds, and the model fits K and lambda there.
TEST(RftFitCommand, FitsTheDynamicTermAcrossSpeeds) {
  std::vector<fs::path> dirs;
  for (const char* v : {"0.1", "0.4"}) {
    const fs::path out = fs::temp_directory_path() / (std::string("intrude_drft_") + v);
    fs::remove_all(out);
    const double drag_s = 0.0015 / std::stod(v);
    const test::Outcome o = test::run_intrude(
        "run " + scenario_with(std::string("drft_") + v,
                               "shape = \"plate\"\nlength = 0.003\nwidth = 0.005\nthickness = 0.001\nattack_angle_deg = 90.0\n"
                               "mode = \"path\"\nsample_interval = 5e-5\npath = [[0.0, 0, 0, -0.5], [0.011, 0, 0, -0.5], [0.0111, " +
                                   std::string(v) + ", 0, 0], [" + std::to_string(0.0111 + drag_s) + ", " + v + ", 0, 0]]\n") +
        " --quiet --out " + out.string());
    ASSERT_EQ(o.exit_code, 0) << o.err;
    dirs.push_back(out);
  }
  const test::Outcome o = test::run_intrude("fit --rft " + dirs[0].string() + " " + dirs[1].string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const nlohmann::json model = read_json(dirs[0] / "rft_model.json");
  ASSERT_EQ(model["drft"].size(), 1u) << model.dump(1);
  EXPECT_DOUBLE_EQ(model["drft"][0]["gamma_deg"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(std::fabs(model["drft"][0]["beta_deg"].get<double>()), 90.0);
  EXPECT_TRUE(model["drft"][0]["lambda"].is_number());
  for (const fs::path& d : dirs) fs::remove_all(d);
}

TEST(RftFitCommand, RefusesAStudyThatIsNotAPath) {
  const fs::path out = fs::temp_directory_path() / "intrude_rft_fit_rod";
  fs::remove_all(out);
  test::Outcome o = test::run_intrude(std::string("run ") + INTRUDE_TEST_DATA_DIR + "/tiny_run.toml --quiet --out " + out.string() +
                                      " --set intruder.speeds=[1.0]");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  o = test::run_intrude("fit --rft " + out.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("intruder.mode = \"path\""), std::string::npos) << o.err;
  fs::remove_all(out);
}

}  // namespace
}  // namespace intrude
