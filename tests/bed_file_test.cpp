// preparation.bed_file: a bed read from a LAMMPS data file instead of the pour. The expected
// values are read from the data file itself by this test's own parser.
#include <gtest/gtest.h>


#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/scenario.hpp"
#include "protocol/bed_file.hpp"
#include "protocol/pour.hpp"

namespace intrude {
namespace {

const std::string kBedFile = INTRUDE_TEST_DATA_DIR "/bed_tiny.data";

Scenario tiny_scenario(double side_m, const std::string& extra) {
  std::ostringstream text;
  text << "[container]\nlength_x = " << side_m << "\nlength_y = " << side_m << "\nheight = 0.03\n"
       << "[preparation]\nbed_height = 0.008\nbed_file = \"" << kBedFile << "\"\n" << extra
       << "[intruder]\ndiameter = 0.004\nmax_depth = 0.001\n[run]\ntimestep = 2e-6\n";
  return parse_scenario(toml::parse(text.str()));
}

struct FileAtom {
  double id, diameter, density, x, y, z, vx, vy, vz;
};

// The data file's atoms with their velocities, by LAMMPS id (a test-side parser); intrude
// numbers the grains in that order.
std::vector<FileAtom> file_atoms() {
  std::ifstream in(kBedFile);
  std::string line, section;
  std::vector<FileAtom> atoms;
  while (std::getline(in, line)) {
    if (line.rfind("Atoms", 0) == 0 || line.rfind("Velocities", 0) == 0) {
      section = line.substr(0, 5);
      continue;
    }
    std::istringstream f(line);
    double id = 0.0, type = 0.0;
    if (section == "Atoms") {
      FileAtom a{};
      if (f >> a.id >> type >> a.diameter >> a.density >> a.x >> a.y >> a.z) atoms.push_back(a);
    } else if (section == "Veloc") {
      double vx, vy, vz;
      if (f >> id >> vx >> vy >> vz) {
        for (FileAtom& a : atoms) {
          if (a.id == id) {
            a.vx = vx; a.vy = vy; a.vz = vz;
          }
        }
      }
    }
  }
  std::sort(atoms.begin(), atoms.end(), [](const FileAtom& a, const FileAtom& b) { return a.id < b.id; });
  return atoms;
}

TEST(BedFile, ReadsEveryGrainShiftedOntoTheContainer) {
  const Scenario sc = tiny_scenario(0.01, "");
  const Particles p = read_bed_file(sc, make_container(sc));
  const std::vector<FileAtom> atoms = file_atoms();
  ASSERT_GT(atoms.size(), 50u);
  ASSERT_EQ(p.size(), atoms.size());
  // The file's box is [0, 1 cm]^2, the container's [-5 mm, 5 mm]^2.
  for (std::size_t k = 0; k < atoms.size(); ++k) {
    const std::size_t i = p.index_of(static_cast<GrainId>(k));
    ASSERT_LT(i, p.size());
    EXPECT_NEAR(p.x[i], atoms[k].x - 0.005, 1e-15);
    EXPECT_NEAR(p.y[i], atoms[k].y - 0.005, 1e-15);
    EXPECT_DOUBLE_EQ(p.z[i], atoms[k].z);
    EXPECT_DOUBLE_EQ(p.radius[i], 0.5 * atoms[k].diameter);
    EXPECT_NEAR(p.mass[i], atoms[k].density * M_PI / 6.0 * std::pow(atoms[k].diameter, 3), 1e-12 * p.mass[i]);
    EXPECT_DOUBLE_EQ(p.motion[i].vz, atoms[k].vz);
  }
}

TEST(BedFile, ReplicateCopiesTheBedSideBySide) {
  const Scenario sc = tiny_scenario(0.02, "replicate = [2, 2]\n");
  const Particles p = read_bed_file(sc, make_container(sc));
  const std::vector<FileAtom> atoms = file_atoms();
  ASSERT_EQ(p.size(), 4 * atoms.size());
  // Each copy sits in its own quarter of the 2 x 2 cm box.
  std::size_t quarter_count[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < p.size(); ++i) ++quarter_count[(p.x[i] > 0.0 ? 1 : 0) + (p.y[i] > 0.0 ? 2 : 0)];
  for (std::size_t q : quarter_count) EXPECT_EQ(q, atoms.size());
}

TEST(BedFile, ABoxThatDoesNotMatchTheContainerIsRefused) {
  const Scenario sc = tiny_scenario(0.012, "");
  try {
    read_bed_file(sc, make_container(sc));
    FAIL() << "a 1 cm bed was accepted for a 1.2 cm container";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "preparation.bed_file");
    EXPECT_NE(e.allowed().find("container.length_x = 0.01"), std::string::npos) << e.what();
  }
}

TEST(BedFile, TheBedFromTheFileIsMeasuredLikeAPouredOne) {
  const Scenario sc = tiny_scenario(0.01, "");
  const Container container = make_container(sc);
  const SettledBed<HertzHistoryLaw> bed = bed_from_file<HertzHistoryLaw>(sc, container, container.walls);
  // The file is the bottom 8 mm of LAMMPS's settled bed (phi_bulk = 0.61, anchors README),
  // cropped to whole grains inside a 1 cm square: its top is cut flat near 8 mm, and a margin
  // of about one radius (1 mm) is empty along the sides, so phi = 0.61 (1 - 2 mm / 10 mm)^2.
  EXPECT_GT(bed.profile.surface_z_m, 0.0065);
  EXPECT_LT(bed.profile.surface_z_m, 0.0095);
  EXPECT_NEAR(bed.profile.phi_bulk, 0.61 * 0.64, 0.04);
  EXPECT_EQ(bed.engine.step_count(), 0u);
}

}  // namespace
}  // namespace intrude
