// `intrude fit` and `intrude predict` end to end: a synthetic study with known constants is
// analysed and fitted, the prediction read back; bad model files, speeds and studies exit 2
// naming the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "io/csv_table.hpp"
#include "run_executable.hpp"
#include "stl_shapes.hpp"
#include "synthetic_study.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;
using test::Outcome;

Outcome intrude(const std::string& args) { return test::run_intrude(args); }

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(ModelCli, FitRecoversTheSyntheticStudysConstantsAndPredictWritesTheCurve) {
  const fs::path dir = test::synthetic_study("intrude_fit_study");
  ASSERT_EQ(intrude("analyze " + dir.string()).exit_code, 0);
  const Outcome fit = intrude("fit " + dir.string());
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const nlohmann::json m = read_json(dir / "model.json");
  const auto& c = m["constants"];
  auto near = [&](const char* key, double truth, double tolerance) {
    EXPECT_NEAR(c[key]["value"].get<double>(), truth, tolerance) << key;
  };
  // SyntheticTruth{}: alpha 35, F/F_z = 1 + 1.2 (1 - t~), F_peak - F_z = 10 N s^2/m^2 v0^2.
  near("alpha", 35.0, 3.0 * c["alpha"]["uncertainty"].get<double>());
  near("crossover_t_tilde", 1.0, 0.15);
  near("peak_exponent", 2.0, 0.15);
  near("peak_prefactor", 10.0 / (3000.0 * 0.02 * 0.02), 1.5);
  EXPECT_EQ(m["sources"][0]["dir"], dir.string());
  const Outcome p = intrude("predict " + (dir / "model.json").string() + " --speed 1.0 --band --out " + (dir / "p.csv").string());
  ASSERT_EQ(p.exit_code, 0) << p.err;
  std::ifstream in(dir / "p.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "depth_m,time_s,force_z_N,force_low_N,force_high_N");
  // The report of a study holding a model draws the prediction over every force curve.
  const Outcome report = intrude("report --quiet " + dir.string());
  ASSERT_EQ(report.exit_code, 0) << report.err;
  std::ifstream predictions(dir / "analysis" / "predictions.csv");
  std::getline(predictions, header);
  EXPECT_EQ(header, "v0_m_s,depth_m,time_s,force_z_N,force_low_N,force_high_N");
  std::ifstream page(dir / "report" / "index.html");
  const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("intrude fit"), std::string::npos);
  // Outside the fitted speeds: a warning, still a curve.
  const Outcome far = intrude("predict " + (dir / "model.json").string() + " --speed 5");
  EXPECT_EQ(far.exit_code, 0);
  EXPECT_NE(far.err.find("outside the fitted speeds"), std::string::npos) << far.err;
}

TEST(ModelCli, BadInputExitsTwoNamingTheKey) {
  const fs::path dir = test::synthetic_study("intrude_fit_bad");
  ASSERT_EQ(intrude("analyze " + dir.string()).exit_code, 0);
  ASSERT_EQ(intrude("fit " + dir.string()).exit_code, 0);
  const std::string model = (dir / "model.json").string();
  auto expect_two = [&](const std::string& args, const std::string& named) {
    const Outcome o = intrude(args);
    EXPECT_EQ(o.exit_code, 2) << args;
    EXPECT_NE(o.err.find(named), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  };
  expect_two("predict " + model + " --speed 0", "--speed");
  expect_two("predict " + model + " --speed -1", "--speed");
  expect_two("predict " + model + " --speed 1 --shape cube", "--shape");
  expect_two("fit " + (dir / "no_such_study").string(), "STUDY_DIR");
  expect_two("fit " + fs::temp_directory_path().string(), "analysis/summary.json");
  nlohmann::json m = read_json(model);
  m["constants"].erase("alpha");
  test::write(dir / "no_alpha.json", m.dump());
  expect_two("predict " + (dir / "no_alpha.json").string() + " --speed 1", "constants.alpha");
  m = read_json(model);
  m["constants"]["decay_length_m"]["value"] = -1.0;
  test::write(dir / "bad_length.json", m.dump());
  expect_two("predict " + (dir / "bad_length.json").string() + " --speed 1", "constants.decay_length_m.value");
  test::write(dir / "broken.json", "{");
  expect_two("predict " + (dir / "broken.json").string() + " --speed 1", "MODEL.json");
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

// A fresh folder holding dir/rft_model.json: Li's generic map (their coefficients over zeta, typed
// here from the paper, not read from the code) scaled by zeta = 1e5 N/m^3.
void write_generic_rft_model(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const char* names[] = {"A00", "A10", "B11", "B01", "B-11", "C11", "C01", "C-11", "D10"};
  const double generic[] = {0.206, 0.169, 0.212, 0.358, 0.055, -0.124, 0.253, 0.007, 0.088};
  std::string model = "{\"kind\": \"rft\", \"coefficients_n_m3\": {";
  for (int i = 0; i < 9; ++i) model += std::string(i ? ", " : "") + "\"" + names[i] + "\": " + std::to_string(1e5 * generic[i]);
  model += "}}\n";
  std::ofstream(dir / "rft_model.json") << model;
}

// intrude predict with an RFT model (intrude fit --rft's kind) and a plate scenario: Li's
// generic map scaled by zeta = 1e5 N/m^3, tiny_plate.toml's 7 x 7 x 2 mm flat plate pushed down
// at 1 m/s. Its bottom is flat, so every strip is at its centre's depth: F_z = zeta A |z_c|
// once the centre is below the surface, and 0 before (by hand, row by row).
TEST(RftPredict, FlatPlateOfTheGenericMap) {
  const fs::path dir = fs::temp_directory_path() / "intrude_rft_predict";
  write_generic_rft_model(dir);
  const Outcome o = intrude("predict " + (dir / "rft_model.json").string() + " --scenario " + INTRUDE_TEST_DATA_DIR +
                            "/tiny_plate.toml --out " + (dir / "p.csv").string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const CsvTable t = CsvTable::read((dir / "p.csv").string());
  ASSERT_GT(t.rows(), 30u);
  const double area = 0.007 * 0.007, half_thickness = 0.001;
  int buried = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const double centre_depth = t.column("depth_m")[i] - half_thickness;
    const double expected = centre_depth > 0.0 ? 1e5 * area * centre_depth : 0.0;
    EXPECT_NEAR(t.column("force_z_N")[i], expected, 1e-9 * (1e5 * area * 0.004)) << "row " << i;
    buried += centre_depth > 0.0;
  }
  EXPECT_GT(buried, 10);
  // Without a scenario, or a rod model with one: exit 2 naming --scenario.
  const Outcome bare = intrude("predict " + (dir / "rft_model.json").string());
  EXPECT_EQ(bare.exit_code, 2);
  EXPECT_NE(bare.err.find("--scenario"), std::string::npos) << bare.err;
  fs::remove_all(dir);
}

// The same map over other shapes' leading surfaces (analysis/rft_surface.hpp), by hand: a
// 12-facet box of the plate's size feels zeta A depth on its flat bottom, with Li's C-11 =
// 0.007 zeta along -x, and nothing on its sides (they move along themselves): the plate's
// force half a thickness deeper, since the plate's strips lie in its mid-plane. A rod of
// diameter D pushed down feels zeta (pi D^2/4) depth on its bottom and nothing on its side.
TEST(RftPredict, AMeshBoxIsThePlateAndARodItsBottom) {
  const fs::path dir = fs::temp_directory_path() / "intrude_rft_predict_shapes";
  write_generic_rft_model(dir);
  test::write_ascii_stl(dir / "box.stl", test::box({0.0035, 0.0035, 0.001}));
  const std::string bed = "seed = 5\n[container]\nlength_x = 0.02\nlength_y = 0.02\nheight = 0.05\n[preparation]\nbed_height = 0.012\n";
  std::ofstream(dir / "plate.toml") << bed << "[intruder]\nshape = \"plate\"\nlength = 0.007\nwidth = 0.007\nthickness = 0.002\n"
                                    << "speeds = [1.0]\nmax_depth = 0.004\n";
  std::ofstream(dir / "mesh.toml") << bed << "[intruder]\nshape = \"mesh\"\nmesh_file = \"box.stl\"\nspeeds = [1.0]\nmax_depth = 0.004\n";
  std::ofstream(dir / "rod.toml") << bed << "[intruder]\nshape = \"rod\"\ndiameter = 0.006\nspeeds = [0.5]\nmax_depth = 0.004\n";
  auto predict = [&](const std::string& name) {
    const Outcome o = intrude("predict " + (dir / "rft_model.json").string() + " --scenario " + (dir / (name + ".toml")).string() +
                              " --out " + (dir / (name + ".csv")).string());
    EXPECT_EQ(o.exit_code, 0) << name << ": " << o.err;
    return CsvTable::read((dir / (name + ".csv")).string());
  };
  const CsvTable plate = predict("plate"), mesh = predict("mesh"), rod = predict("rod");
  // --set as intrude run takes it: the rod's diameter doubled is four times the force.
  const Outcome wide = intrude("predict " + (dir / "rft_model.json").string() + " --scenario " + (dir / "rod.toml").string() +
                               " --set intruder.diameter=0.012 --out " + (dir / "wide.csv").string());
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  const CsvTable wide_rod = CsvTable::read((dir / "wide.csv").string());
  ASSERT_EQ(wide_rod.rows(), rod.rows());
  EXPECT_NEAR(wide_rod.column("force_z_N").back(), 4.0 * rod.column("force_z_N").back(), 1e-8 * wide_rod.column("force_z_N").back());
  const Outcome typo = intrude("predict " + (dir / "rft_model.json").string() + " --scenario " + (dir / "rod.toml").string() +
                               " --set intruder.diamter=0.012");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("intruder.diamter"), std::string::npos) << typo.err;
  ASSERT_EQ(mesh.rows(), plate.rows());
  ASSERT_GT(mesh.rows(), 30u);
  const double scale = 1e5 * 0.007 * 0.007 * 0.005;  // the largest force; the CSV has 9 digits
  const std::size_t half_thickness_rows = 10;  // 1 mm of depth at run.sample_depth = 0.1 mm
  for (std::size_t i = 0; i < mesh.rows(); ++i) {
    const double depth = mesh.column("depth_m")[i];
    EXPECT_EQ(depth, plate.column("depth_m")[i]) << "row " << i;
    const double expected = depth > 0.0 ? 1e5 * 0.007 * 0.007 * depth : 0.0;
    EXPECT_NEAR(mesh.column("force_z_N")[i], expected, 1e-8 * scale) << "row " << i;
    EXPECT_NEAR(mesh.column("force_x_N")[i], -0.007 * expected, 1e-8 * scale) << "row " << i;
    EXPECT_NEAR(mesh.column("force_y_N")[i], 0.0, 1e-8 * scale) << "row " << i;
    if (i + half_thickness_rows < plate.rows()) {
      EXPECT_NEAR(mesh.column("force_z_N")[i], plate.column("force_z_N")[i + half_thickness_rows], 1e-8 * scale) << "row " << i;
    }
  }
  ASSERT_GT(rod.rows(), 30u);
  const double disk = M_PI * 0.003 * 0.003;
  int buried = 0;
  for (std::size_t i = 0; i < rod.rows(); ++i) {
    const double depth = rod.column("depth_m")[i];
    const double expected = depth > 0.0 ? 1e5 * disk * depth : 0.0;
    EXPECT_NEAR(rod.column("force_z_N")[i], expected, 1e-8 * 1e5 * disk * 0.005) << "row " << i;
    EXPECT_NEAR(rod.column("force_x_N")[i], -0.007 * expected, 1e-8 * 1e5 * disk * 0.005) << "row " << i;
    buried += depth > 0.0;
  }
  EXPECT_GT(buried, 30);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace intrude
