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

// intrude predict with an RFT model (intrude fit --rft's kind) and a plate scenario: Li's
// generic map scaled by zeta = 1e5 N/m^3, tiny_plate.toml's 7 x 7 x 2 mm flat plate pushed down
// at 1 m/s. Its bottom is flat, so every strip is at its centre's depth: F_z = zeta A |z_c|
// once the centre is below the surface, and 0 before (by hand, row by row).
TEST(RftPredict, FlatPlateOfTheGenericMap) {
  const fs::path dir = fs::temp_directory_path() / "intrude_rft_predict";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const char* names[] = {"A00", "A10", "B11", "B01", "B-11", "C11", "C01", "C-11", "D10"};
  const double generic[] = {0.206, 0.169, 0.212, 0.358, 0.055, -0.124, 0.253, 0.007, 0.088};
  std::string model = "{\"kind\": \"rft\", \"coefficients_n_m3\": {";
  for (int i = 0; i < 9; ++i) model += std::string(i ? ", " : "") + "\"" + names[i] + "\": " + std::to_string(1e5 * generic[i]);
  model += "}}\n";
  std::ofstream(dir / "rft_model.json") << model;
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

}  // namespace
}  // namespace intrude
