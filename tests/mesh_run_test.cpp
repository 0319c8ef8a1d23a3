// A mesh intruder end to end (intruder.shape = "mesh"): a 12-facet box against the analytic
// plate of the same size, and a 128-sided rod against the analytic rod, each in tiny_run's
// bed; a stopped mesh run resumes to the same bytes (the mesh is attached again, not read from
// the checkpoint); a bad STL file exits 2 naming the file and the facet; a grain rebounds from a
// facet as from the analytic plane.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "contact/hertz_history.hpp"
#include <nlohmann/json.hpp>

#include "core/vec3.hpp"
#include "engine/engine.hpp"
#include "geometry/triangle_mesh.hpp"
#include "io/bed_checkpoint.hpp"
#include "io/csv_table.hpp"
#include "io/scenario.hpp"
#include "resume_support.hpp"
#include "run_executable.hpp"
#include "stl_shapes.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;
using test::box;
using test::rod;
using test::write_ascii_stl;

fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("intrude_mesh_" + name); }

std::string scenario(const std::string& name, const std::string& intruder) {
  const fs::path p = temp(name + ".toml");
  std::ofstream(p) << "seed = 5\nthreads = 2\n[container]\nlength_x = 0.02\nlength_y = 0.02\nheight = 0.05\n[preparation]\n"
                      "bed_height = 0.012\n[run]\ntimestep = 1.5e-6\n[analysis]\nreport = false\n[intruder]\nspeeds = [1.0]\n"
                      "max_depth = 0.004\n"
                   << intruder;
  return p.string();
}

fs::path run(const std::string& name, const std::string& intruder, const std::string& flags = "") {
  const fs::path out = temp(name);
  fs::remove_all(out);
  const test::Outcome o = test::run_intrude("run " + scenario(name, intruder) + " --quiet --out " + out.string() + " " + flags);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  return out;
}

double mean_force_z(const fs::path& dir, double from_m, double to_m) {
  const CsvTable t = CsvTable::read((dir / "v1.000" / "force.csv").string());
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.column("depth_m")[i] < from_m || t.column("depth_m")[i] > to_m) continue;
    sum += t.column("force_z_N")[i];
    ++n;
  }
  return n ? sum / n : NAN;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The mesh box is the plate's geometry to 1e-15 (tests/stl_test.cpp), so the runs agree to
// rounding at first and part only as the bed's chaos amplifies the last bits: the first
// millimetre's rows within 1e-4, the mean over 1 to 4 mm within 5 %. `plate_keys` and
// `mesh_keys` add to the plate's and the box mesh's [intruder] tables.
void expect_box_feels_what_the_plate_feels(const std::string& name, const std::string& plate_keys, const std::string& mesh_keys) {
  const std::string stl = "box_" + name + ".stl";
  write_ascii_stl(temp(stl), box({0.0035, 0.0025, 0.001}));
  const fs::path plate = run("plate_" + name, "shape = \"plate\"\nlength = 0.007\nwidth = 0.005\nthickness = 0.002\n" + plate_keys);
  const fs::path mesh = run("mesh_" + name, "shape = \"mesh\"\nmesh_file = \"intrude_mesh_" + stl + "\"\n" + mesh_keys);
  const CsvTable a = CsvTable::read((plate / "v1.000" / "force.csv").string());
  const CsvTable b = CsvTable::read((mesh / "v1.000" / "force.csv").string());
  ASSERT_EQ(a.rows(), b.rows());
  for (std::size_t i = 0; i < a.rows() && a.column("depth_m")[i] < 0.001; ++i) {
    const double tolerance = 1e-4 * std::fabs(a.column("force_z_N")[i]) + 1e-9;
    EXPECT_NEAR(b.column("force_z_N")[i], a.column("force_z_N")[i], tolerance) << "row " << i;
    EXPECT_NEAR(b.column("force_x_N")[i], a.column("force_x_N")[i], tolerance) << "row " << i;
  }
  const double fa = mean_force_z(plate, 0.001, 0.004), fb = mean_force_z(mesh, 0.001, 0.004);
  EXPECT_NEAR(fb / fa, 1.0, 0.05) << fa << " " << fb;
  fs::remove_all(plate);
  fs::remove_all(mesh);
}

TEST(MeshRun, BoxFeelsWhatThePlateFeels) { expect_box_feels_what_the_plate_feels("flat", "", ""); }

// intruder.mesh_rotation_deg = [0, 30, 0] turns the box about y as attack_angle_deg = 30 tilts
// the plate (its +x end down): the same geometry through two codes.
TEST(MeshRun, TurnedBoxFeelsWhatTheTiltedPlateFeels) {
  expect_box_feels_what_the_plate_feels("tilted", "attack_angle_deg = 30.0\n", "mesh_rotation_deg = [0.0, 30.0, 0.0]\n");
}

// A turn of 90 about z swaps the box's x and y extents.
TEST(MeshRun, TurnAboutZSwapsTheBoxsExtents) {
  write_ascii_stl(temp("box_z90.stl"), box({0.0035, 0.0025, 0.001}));
  auto extents = [](const std::string& path) {
    const Scenario sc = parse_scenario(toml::parse_file(path));
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3& v : sc.intruder.mesh->vertices()) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    return hi - lo;
  };
  // parse_scenario reads the file as named (the run command names it relative to the scenario).
  const std::string mesh = "shape = \"mesh\"\nmesh_file = \"" + temp("box_z90.stl").string() + "\"\n";
  const Vec3 flat = extents(scenario("box_z0", mesh));
  const Vec3 turned = extents(scenario("box_z90", mesh + "mesh_rotation_deg = [0.0, 0.0, 90.0]\n"));
  EXPECT_NEAR(flat.x, 0.007, 1e-15);
  EXPECT_NEAR(flat.y, 0.005, 1e-15);
  EXPECT_NEAR(turned.x, 0.005, 1e-15);
  EXPECT_NEAR(turned.y, 0.007, 1e-15);
  EXPECT_NEAR(turned.z, 0.002, 1e-15);
  const test::Outcome o = test::run_intrude("run " + scenario("box_z200", mesh + "mesh_rotation_deg = [0.0, 0.0, 200.0]\n") +
                                            " --quiet --out " + temp("box_z200").string());
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find("intruder.mesh_rotation_deg"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(temp("box_z200") / "summary.json"));
  const test::Outcome rod = test::run_intrude("run " + scenario("rod_turned", "mesh_rotation_deg = [0.0, 0.0, 10.0]\n") +
                                              " --quiet --out " + temp("rod_turned").string());
  EXPECT_EQ(rod.exit_code, 2) << rod.err;
  EXPECT_NE(rod.err.find("is for intruder.shape = \"mesh\" only"), std::string::npos) << rod.err;
  fs::remove_all(temp("box_z200"));
  fs::remove_all(temp("rod_turned"));
}

// Polygon rods against the analytic rod (6 mm across, 3 grains) over the same 4 realizations,
// the mean force over 1 to 4 mm. A polygon's sides lie inside the circle by up to
// r (1 - cos(pi / n)): 0.9 um at 128 sides, 0.014 um at 1024, against contact overlaps of a few
// um, so the faceted rod feels less, and less so the more sides it has. Measured when this was
// written: 0.934 of the rod's force at 128 sides (each realization 0.92-0.95), 0.984 at 1024.
// The test asks for the convergence, and for 1024 sides within 3 % (three times the standard
// error of the realizations' ratio).
double mean_over_realizations(const fs::path& dir) {
  double sum = 0.0;
  for (const char* r : {"v1.000", "v1.000_r1", "v1.000_r2", "v1.000_r3"}) {
    const CsvTable t = CsvTable::read((dir / r / "force.csv").string());
    double s = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if (t.column("depth_m")[i] < 0.001 || t.column("depth_m")[i] > 0.004) continue;
      s += t.column("force_z_N")[i];
      ++n;
    }
    sum += s / n;
  }
  return sum / 4.0;
}

TEST(MeshRun, PolygonRodsConvergeToTheRod) {
  write_ascii_stl(temp("rod128.stl"), rod(0.003, 0.02, 128));
  write_ascii_stl(temp("rod1024.stl"), rod(0.003, 0.02, 1024));
  const std::string four = "realizations = 4\n";
  const fs::path analytic = run("rod_analytic", four + "diameter = 0.006\n");
  const fs::path coarse = run("rod_128", four + "shape = \"mesh\"\nmesh_file = \"intrude_mesh_rod128.stl\"\n");
  const fs::path fine = run("rod_1024", four + "shape = \"mesh\"\nmesh_file = \"intrude_mesh_rod1024.stl\"\n");
  const double fa = mean_over_realizations(analytic), f128 = mean_over_realizations(coarse), f1024 = mean_over_realizations(fine);
  std::cout << "polygon rods / analytic rod: 128 sides " << f128 / fa << ", 1024 sides " << f1024 / fa << "\n";
  EXPECT_LT(f128, f1024);
  EXPECT_NEAR(f1024 / fa, 1.0, 0.03);
  for (const fs::path& d : {analytic, coarse, fine}) fs::remove_all(d);
}

TEST(MeshRun, InterruptedRunResumesToTheSameBytes) {
  write_ascii_stl(temp("box_resume.stl"), box({0.0035, 0.0025, 0.001}));
  const std::string intruder = "shape = \"mesh\"\nmesh_file = \"intrude_mesh_box_resume.stl\"\n";
  const fs::path whole = run("resume_whole", intruder, "--set run.checkpoint_interval=0.001");
  const auto bed = read_bed_checkpoint<HertzHistoryLaw::History>((whole / "bed.checkpoint").string());
  const fs::path cut = temp("resume_cut");
  fs::remove_all(cut);
  const std::string args = "run " + scenario("resume_cut", intruder) + " --quiet --resume --out " + cut.string() +
                           " --set run.checkpoint_interval=0.001 ";
  test::expect_resumed_bytes(args, bed.step, 2500, cut, whole, "v1.000");
  fs::remove_all(whole);
  fs::remove_all(cut);
}

// A mesh on a path writes its stress map per facet: the box pushed down and dragged along +x
// has 12 facet lines per window, and in the drag's window the facets' forces sum to a force
// against the motion; a second run on 1 thread gives the same bytes.
TEST(MeshRun, StressMapPerFacetOnAPath) {
  write_ascii_stl(temp("box_path.stl"), box({0.0035, 0.0025, 0.001}));
  const std::string intruder = "shape = \"mesh\"\nmesh_file = \"intrude_mesh_box_path.stl\"\nmode = \"path\"\n"
                               "path = [[0.0, 0, 0, -0.5], [0.01, 0, 0, -0.5], [0.0101, 0.3, 0, 0], [0.016, 0.3, 0, 0]]\n";
  const fs::path out = temp("box_path_out");
  fs::remove_all(out);
  std::string text = slurp(scenario("box_path", intruder));
  text.replace(text.find("speeds = [1.0]\nmax_depth = 0.004\n"), std::string("speeds = [1.0]\nmax_depth = 0.004\n").size(), "");
  std::ofstream(temp("box_path.toml")) << text;
  test::Outcome o = test::run_intrude("run " + temp("box_path.toml").string() + " --quiet --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const CsvTable t = CsvTable::read((out / "path" / "stress_map.csv").string());
  EXPECT_EQ(t.rows(), 3u * 12u);
  double fx = 0.0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.column("segment")[i] == 2.0) fx += t.column("force_x_N")[i];
  }
  EXPECT_LT(fx, 0.0);
  const fs::path one = temp("box_path_out1");
  fs::remove_all(one);
  o = test::run_intrude("run " + temp("box_path.toml").string() + " --quiet --threads 1 --out " + one.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(slurp(one / "path" / "stress_map.csv"), slurp(out / "path" / "stress_map.csv"));
  EXPECT_TRUE(fs::exists(out / "path" / "stress_w2.vtu"));
  // Its stress map is the raw material of a local RFT fit (any shape); the plate-level fit
  // refuses a mesh and names the way that takes it.
  o = test::run_intrude("fit --rft --local " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const nlohmann::json model = nlohmann::json::parse(slurp(out / "rft_model.json"));
  EXPECT_NE(model["source"].get<std::string>().find("local"), std::string::npos);
  EXPECT_GT(model["sample_count"].get<int>(), 0);
  o = test::run_intrude("fit --rft " + out.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("--local"), std::string::npos) << o.err;
  fs::remove_all(out);
  fs::remove_all(one);
}

TEST(MeshRun, BadMeshFilesExitTwoNamingFileAndFacet) {
  write_ascii_stl(temp("nan.stl"), box({0.0035, 0.0025, 0.001}), "nan 0 0");
  const fs::path out = temp("nan_out");
  fs::remove_all(out);
  test::Outcome o = test::run_intrude("run " + scenario("nan", "shape = \"mesh\"\nmesh_file = \"intrude_mesh_nan.stl\"\n") + " --quiet --out " +
                                      out.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("intrude_mesh_nan.stl"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("facet 3"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  o = test::run_intrude("run " + scenario("nofile", "shape = \"mesh\"\n") + " --quiet --out " + out.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("intruder.mesh_file"), std::string::npos) << o.err;
  write_ascii_stl(temp("tiny.stl"), box({0.0002, 0.0002, 0.0002}));
  o = test::run_intrude("run " + scenario("tiny", "shape = \"mesh\"\nmesh_file = \"intrude_mesh_tiny.stl\"\n") + " --quiet --out " + out.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("larger than a grain"), std::string::npos) << o.err;
  o = test::run_intrude("run " + scenario("meshkey", "diameter = 0.006\nmesh_scale = 2.0\n") + " --quiet --out " + out.string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("intruder.mesh_scale"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

using test::box;

// A grain striking a mesh's facet rebounds as from the analytic plane (issue 29): a 2 cm
// box's top face at z = 0 against Body::plane at z = 0, a 1 mm grain arriving at 0.5 m/s
// straight down and obliquely with spin; the velocities after the contact agree to 1e-12.
Vec3 rebound(const Body& surface, const Vec3& velocity, const Vec3& spin) {
  Particles p;
  p.add({{0.001, -0.002, 0.0012}, velocity, spin, 1e-3, 2500.0, 0});
  EngineSettings s;
  s.gravity = {};
  s.timestep_s = 1e-7;
  Engine<HertzHistoryLaw> engine(std::move(p), Domain{{-0.03, -0.03, -0.03}, {0.03, 0.03, 0.03}}, {surface},
                                 LawTable<HertzHistoryLaw>::uniform({1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false}, 1), s);
  engine.compute_forces();
  engine.run(20000);
  return engine.particles().velocity(0);
}

TEST(MeshContact, GrainReboundsFromAFacetAsFromThePlane) {
  const TriangleMesh cube(box({0.01, 0.01, 0.01}));
  Body mesh_body;
  mesh_body.shape = BodyShape::mesh;
  mesh_body.mesh = &cube;
  mesh_body.origin = {0.0, 0.0, -0.01};  // its top face at z = 0
  const Body plane = Body::plane({0, 0, 0}, {0, 0, 1});
  for (const auto& [v, w] : {std::pair{Vec3{0, 0, -0.5}, Vec3{}}, std::pair{Vec3{0.3, -0.1, -0.4}, Vec3{20.0, 5.0, -3.0}}}) {
    const Vec3 a = rebound(plane, v, w), b = rebound(mesh_body, v, w);
    ASSERT_GT(a.z, 0.1);  // it did bounce
    EXPECT_NEAR(b.x, a.x, 1e-12);
    EXPECT_NEAR(b.y, a.y, 1e-12);
    EXPECT_NEAR(b.z, a.z, 1e-12);
  }
}

}  // namespace
}  // namespace intrude
