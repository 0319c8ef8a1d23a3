// Reading LAMMPS `atom_style sphere` data files and replicating a bed as LAMMPS does.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/lammps_data.hpp"

namespace intrude {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

const char* kTwoGrains = R"(LAMMPS data file via write_data

2 atoms
1 atom types

0 0.01 xlo xhi
0 0.02 ylo yhi
0 0.05 zlo zhi

Atoms # sphere

2 1 0.002 3000 0.009 0.001 0.004 -1 0 0
1 1 0.0018 2500 0.005 0.015 0.002 0 0 0

Velocities

1 0.1 0 0 0 0 5
2 0 0 -0.2 0 0 0
)";

TEST(LammpsData, ReadsBoxGrainsAndVelocitiesInIdOrder) {
  const LammpsBed bed = read_lammps_data(write_file("intrude_two.data", kTwoGrains));
  EXPECT_DOUBLE_EQ(bed.domain.hi.x, 0.01);
  EXPECT_DOUBLE_EQ(bed.domain.hi.y, 0.02);
  ASSERT_EQ(bed.grains.size(), 2u);
  EXPECT_DOUBLE_EQ(bed.grains[0].radius, 0.0009);  // id 1: diameter 1.8 mm
  EXPECT_DOUBLE_EQ(bed.grains[0].density, 2500.0);
  EXPECT_DOUBLE_EQ(bed.grains[0].position.y, 0.015);
  EXPECT_DOUBLE_EQ(bed.grains[0].velocity.x, 0.1);
  EXPECT_DOUBLE_EQ(bed.grains[0].angular_velocity.z, 5.0);
  EXPECT_DOUBLE_EQ(bed.grains[1].velocity.z, -0.2);
}

TEST(LammpsData, ReplicatesWithShiftsAndImageFlags) {
  const LammpsBed bed = read_lammps_data(write_file("intrude_two_rep.data", kTwoGrains));
  const LammpsBed big = replicate(bed, 2, 3);
  ASSERT_EQ(big.grains.size(), 12u);
  EXPECT_DOUBLE_EQ(big.domain.hi.x, 0.02);
  EXPECT_DOUBLE_EQ(big.domain.hi.y, 0.06);
  // Every copy is the original shifted by whole box lengths.
  double sum_x = 0.0;
  for (const auto& g : big.grains) sum_x += g.position.x;
  EXPECT_NEAR(sum_x, 3.0 * ((0.005 + 0.009) * 2 + 0.01 * 2), 1e-12);
}

TEST(LammpsData, MalformedFilesNameTheFile) {
  const std::string missing_section = write_file("intrude_bad1.data", "x\n\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n");
  const std::string short_row = write_file("intrude_bad2.data",
      "x\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # sphere\n\n1 1 0.002 3000 0.5\n");
  for (const auto& path : {missing_section, short_row, std::string("/nonexistent/bed.data")}) {
    try {
      read_lammps_data(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), path);
    }
  }
}

}  // namespace
}  // namespace intrude
