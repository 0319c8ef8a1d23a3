// A plate driven through the tiny bed by intrude run: force.csv's new columns (the reference
// point, last) follow the prescribed straight line along direction_deg; the rod's reference
// point is its bottom centre; a plate's study has no in-situ analysis and intrude analyze
// still analyses its force curve.
#include <gtest/gtest.h>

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

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// tiny_plate.toml is tiny_run.toml's bed with a 7 x 7 x 2 mm plate.
fs::path run_tiny(const std::string& name, const std::string& file, const std::string& sets) {
  const fs::path out = fs::temp_directory_path() / ("intrude_plate_run_" + name);
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude(std::string("run ") + INTRUDE_TEST_DATA_DIR + "/" + file + " --quiet --out " +
                                            out.string() + " --set intruder.speeds=[1.0] " + sets);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  return out;
}

const char* kColumns =
    "time_s,depth_m,tip_z_m,force_x_N,force_y_N,force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm,contacts,speed_m_s,x_m,y_m,z_m,"
    "v_x_m_s,v_y_m_s,v_z_m_s,omega_x_rad_s,omega_y_rad_s,omega_z_rad_s,q_w,q_x,q_y,q_z";

// Tilted by 30 degrees, driven at 1 m/s along -70 degrees: between any two rows the centre
// moves by v (t2 - t1) (cos -60, 0, sin -60), and the tip stays the same distance below it.
TEST(PlateRun, ReferencePointFollowsTheStraightLine) {
  const fs::path out = run_tiny("oblique", "tiny_plate.toml",
                                "--set intruder.length=0.006 --set intruder.width=0.005 --set intruder.attack_angle_deg=30.0 "
                                "--set intruder.direction_deg=-70.0");
  const fs::path force = out / "v1.000" / "force.csv";
  ASSERT_TRUE(fs::exists(force));
  EXPECT_EQ(first_line(force), kColumns);
  const CsvTable t = CsvTable::read(force.string());
  ASSERT_GT(t.rows(), 10u);
  const auto& time = t.column("time_s");
  const auto& x = t.column("x_m");
  const auto& y = t.column("y_m");
  const auto& z = t.column("z_m");
  const auto& tip = t.column("tip_z_m");
  const double cx = std::cos(-70.0 * M_PI / 180.0), cz = std::sin(-70.0 * M_PI / 180.0), v = 1.0;
  // Lowest corner below the centre: hx sin 30 + hz cos 30.
  const double reach = 0.003 * 0.5 + 0.001 * std::sqrt(0.75);
  for (std::size_t i = 1; i < t.rows(); ++i) {
    const double dt = time[i] - time[0];
    EXPECT_NEAR(x[i] - x[0], v * dt * cx, 1e-11) << "row " << i;
    EXPECT_NEAR(z[i] - z[0], v * dt * cz, 1e-11) << "row " << i;
    EXPECT_EQ(y[i], 0.0);
    EXPECT_NEAR(z[i] - tip[i], reach, 1e-8) << "row " << i;  // tip_z_m is printed to 9 digits
  }
  // It started on the z axis: the first row's x is its travel since the start, x / cos = z drop / sin.
  const nlohmann::json run = read_json(out / "v1.000" / "run.json");
  EXPECT_EQ(run["shape"], "plate");
  EXPECT_DOUBLE_EQ(run["direction_deg"].get<double>(), -70.0);
  const double start_centre_z = run["start_tip_z_m"].get<double>() + reach;
  EXPECT_NEAR(x[0] / cx, (z[0] - start_centre_z) / cz, 1e-10);
  EXPECT_GT(x[0], 0.0);
  // The run ends where the lowest point is max_depth below the surface (within a row).
  const double surface = run["surface_z_m"].get<double>();
  EXPECT_NEAR(surface - tip.back(), 0.004, 1e-4 + 1e-9);
  // Downward speed column: v sin 70.
  EXPECT_NEAR(t.column("speed_m_s").back(), -cz, 1e-9);
  fs::remove_all(out);
}

TEST(PlateRun, StudyWithoutProbesAnalysesItsForceCurve) {
  const fs::path out = run_tiny("flat", "tiny_plate.toml", "");
  const nlohmann::json summary = read_json(out / "summary.json");
  ASSERT_TRUE(summary.contains("in_situ_analysis"));
  EXPECT_EQ(summary["in_situ_analysis"], false);
  const CsvTable t = CsvTable::read((out / "v1.000" / "force.csv").string());
  ASSERT_GT(t.rows(), 10u);
  for (std::size_t i = 0; i < t.rows(); ++i) {
    EXPECT_EQ(t.column("x_m")[i], 0.0);
    EXPECT_NEAR(t.column("z_m")[i] - t.column("tip_z_m")[i], 0.001, 1e-8);
  }
  EXPECT_GT(t.column("force_z_N").back(), 0.0);  // the grains hold it up
  const test::Outcome o = test::run_intrude("analyze " + out.string());
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_TRUE(fs::exists(out / "analysis" / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "analysis" / "force_curves.csv"));
  EXPECT_FALSE(fs::exists(out / "analysis" / "fields.csv"));  // no probes, no fields
  EXPECT_TRUE(fs::exists(out / "analysis" / "force_curves.csv") || fs::exists(out / "analysis"));
  fs::remove_all(out);
}

// The rod's reference point is the centre of its bottom disk: on the axis, at the tip.
TEST(PlateRun, RodReferencePointIsItsBottomCentre) {
  const fs::path out = run_tiny("rod", "tiny_run.toml", "");
  const fs::path force = out / "v1.000" / "force.csv";
  EXPECT_EQ(first_line(force), kColumns);
  const CsvTable t = CsvTable::read(force.string());
  ASSERT_GT(t.rows(), 10u);
  for (std::size_t i = 0; i < t.rows(); ++i) {
    EXPECT_EQ(t.column("x_m")[i], 0.0);
    EXPECT_EQ(t.column("y_m")[i], 0.0);
    EXPECT_NEAR(t.column("z_m")[i], t.column("tip_z_m")[i], 1e-8);
  }
  EXPECT_FALSE(read_json(out / "summary.json").contains("in_situ_analysis"));
  fs::remove_all(out);
}

// A tilted, oblique plate's run stopped by a NaN after its checkpoints (version 3: the plate's
// axes and size, the rows' positions), then resumed: the bytes of the uninterrupted run.
TEST(PlateRun, InterruptedRunResumesToTheSameBytes) {
  const std::string sets = "--set intruder.length=0.006 --set intruder.width=0.005 --set intruder.attack_angle_deg=30.0 "
                           "--set intruder.direction_deg=-70.0 --set run.checkpoint_interval=0.001 ";
  const fs::path whole = run_tiny("resume_whole", "tiny_plate.toml", sets);
  const auto bed = read_bed_checkpoint<HertzHistoryLaw::History>((whole / "bed.checkpoint").string());
  const fs::path cut = fs::temp_directory_path() / "intrude_plate_run_resume_cut";
  fs::remove_all(cut);
  const std::string args = std::string("run ") + INTRUDE_TEST_DATA_DIR + "/tiny_plate.toml --quiet --resume --out " + cut.string() +
                           " --set intruder.speeds=[1.0] " + sets;
  test::expect_resumed_bytes(args, bed.step, 2500, cut, whole, "v1.000");
  fs::remove_all(whole);
  fs::remove_all(cut);
}

}  // namespace
}  // namespace intrude
