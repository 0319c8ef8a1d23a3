// Physics of the plate on tiny_run's bed (the same bed for every run: the same bed_checksum),
// each driven at 0.5 m/s to 5.5 mm, a mean over two realizations of the force rows with the
// lowest point 3 to 5.5 mm deep:
//
// - The sideways force of a plate tilted by beta and pushed straight down follows the tilt:
//   the grains push on its bottom face along the face's inward normal (sin beta, 0, cos beta),
//   so F_x > 0 for beta = +45 degrees (its +x end down) and F_x < 0 for -45 (Li, Zhang &
//   Goldman, Science 2013: alpha_x's sign follows the tilt); a flat plate has none on average.
// - A flat square plate with the rod's bottom area feels a force of the rod's order: the
//   ratio in [0.5, 2]. Resistive-force theory, adding up surface elements, gives 1 for the
//   bottom faces; this is the weaker "same order" check, not that agreement: on this bed of
//   2.5 rod diameters, with a rod of 4 grain diameters, the plate feels more (measured when
//   this was written: 1.33 at 2-4 mm over 4 realizations, 1.20 to 1.54 each; 1.62 here at
//   3-5.5 mm over 2), which the square's 13 % longer perimeter alone does not explain. A
//   bed wide and deep enough for the 20 % agreement is a later slice's run, not a test.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/csv_table.hpp"
#include "run_executable.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

struct MeanLoad {
  double force_x_N = 0.0, force_z_N = 0.0;
  std::string bed_checksum;
};

// The rod's bottom area pi D^2 / 4 for D = 8 mm as a square: side D sqrt(pi) / 2 = 7.0898 mm.
const char* kSquare = "--set intruder.length=0.0070898 --set intruder.width=0.0070898";

MeanLoad run_and_average(const std::string& name, const std::string& file, const std::string& sets) {
  const fs::path out = fs::temp_directory_path() / ("intrude_plate_physics_" + name);
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude(std::string("run ") + INTRUDE_TEST_DATA_DIR + "/" + file + " --quiet --out " +
                                            out.string() + " --set intruder.speeds=[0.5] --set intruder.realizations=2 --set intruder.max_depth=0.0055 " +
                                            sets);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  MeanLoad mean;
  for (const char* run : {"v0.500", "v0.500_r1"}) {
    const CsvTable t = CsvTable::read((out / run / "force.csv").string());
    double fx = 0.0, fz = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      const double depth = t.column("depth_m")[i];
      if (depth < 0.003 || depth > 0.0055) continue;
      fx += t.column("force_x_N")[i];
      fz += t.column("force_z_N")[i];
      ++n;
    }
    EXPECT_GT(n, 10) << run;
    mean.force_x_N += 0.5 * fx / n;
    mean.force_z_N += 0.5 * fz / n;
    std::ifstream in(out / run / "run.json");
    mean.bed_checksum = nlohmann::json::parse(in)["bed_checksum"].get<std::string>();
  }
  fs::remove_all(out);
  return mean;
}

TEST(PlatePhysics, SidewaysForceFollowsTheTiltAndTheFlatPlateFeelsTheRodsOrderOfForce) {
  const std::string square = kSquare;
  const MeanLoad rod = run_and_average("rod", "tiny_run.toml", "");
  const MeanLoad flat = run_and_average("flat", "tiny_plate.toml", square);
  const MeanLoad down_x = run_and_average("plus45", "tiny_plate.toml", square + " --set intruder.attack_angle_deg=45.0");
  const MeanLoad up_x = run_and_average("minus45", "tiny_plate.toml", square + " --set intruder.attack_angle_deg=-45.0");
  for (const MeanLoad* m : {&flat, &down_x, &up_x}) EXPECT_EQ(m->bed_checksum, rod.bed_checksum);

  // The signs, each beyond a twentieth of the upward force, and the mirror pair apart by more
  // than a fifth of it. Measured when this was written: F_x/F_z = +0.15 and -0.24 (and over 4
  // realizations, each of its tilt's sign); the tilted plate's upper end is still near the
  // surface at these depths, so neither is yet Li's 0.39.
  EXPECT_GT(down_x.force_x_N, 0.05 * down_x.force_z_N) << down_x.force_x_N << " N sideways, " << down_x.force_z_N << " N up";
  EXPECT_LT(up_x.force_x_N, -0.05 * up_x.force_z_N) << up_x.force_x_N << " N sideways, " << up_x.force_z_N << " N up";
  EXPECT_GT(down_x.force_x_N - up_x.force_x_N, 0.2 * 0.5 * (down_x.force_z_N + up_x.force_z_N));
  EXPECT_LT(std::fabs(flat.force_x_N), 0.05 * flat.force_z_N) << flat.force_x_N;

  ASSERT_GT(rod.force_z_N, 0.0);
  const double ratio = flat.force_z_N / rod.force_z_N;
  EXPECT_GT(ratio, 0.5) << flat.force_z_N << " N on the plate, " << rod.force_z_N << " N on the rod";
  EXPECT_LT(ratio, 2.0) << flat.force_z_N << " N on the plate, " << rod.force_z_N << " N on the rod";
  std::cout << "plate/rod force " << ratio << "; tilted +45: F_x/F_z = " << down_x.force_x_N / down_x.force_z_N
            << ", -45: " << up_x.force_x_N / up_x.force_z_N << "\n";
}

}  // namespace
}  // namespace intrude
