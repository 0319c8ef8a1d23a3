// `intrude run` end to end on a bed of a few hundred grains: the contract's files, and the
// same bytes whether the speeds run one after the other or side by side on fewer threads.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int run(const std::string& args) {
  const int status = std::system((std::string(INTRUDE_EXECUTABLE) + " run " + INTRUDE_TEST_DATA_DIR +
                                  "/tiny_run.toml --quiet --force " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RunEndToEnd, WritesTheContractFilesIdenticallyForAnyJobCount) {
  const fs::path a = fs::temp_directory_path() / "intrude_e2e_a", b = fs::temp_directory_path() / "intrude_e2e_b";
  ASSERT_EQ(run("--out " + a.string() + " --jobs 1 --threads 2"), 0);
  ASSERT_EQ(run("--out " + b.string() + " --jobs 2 --threads 1"), 0);

  const auto summary = nlohmann::json::parse(slurp(a / "summary.json"));
  EXPECT_GT(summary["n_grains"].get<int>(), 100);
  EXPECT_GT(summary["phi0"].get<double>(), 0.5);
  EXPECT_LT(summary["phi0"].get<double>(), 0.66);
  ASSERT_EQ(summary["runs"].size(), 2u);
  for (const auto& r : summary["runs"]) {
    const fs::path csv = a / r["force_csv"].get<std::string>();
    const std::string text = slurp(csv);
    EXPECT_EQ(text.substr(0, text.find('\n')),
              "time_s,depth_m,tip_z_m,force_x_N,force_y_N,force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm,contacts,speed_m_s,x_m,y_m,"
              "z_m,v_x_m_s,v_y_m_s,v_z_m_s,omega_x_rad_s,omega_y_rad_s,omega_z_rad_s,q_w,q_x,q_y,q_z");
    const auto run_json = nlohmann::json::parse(slurp(a / r["run_json"].get<std::string>()));
    for (const char* key : {"v0_m_s", "diameter_m", "gravity_m_s2", "friction", "grain_density_kg_m3",
                            "grain_diameter_m", "n_grains", "timestep_s", "steps", "wall_s"}) {
      EXPECT_TRUE(run_json.contains(key)) << key;
    }
    EXPECT_EQ(run_json["v0_m_s"], r["v0_m_s"]);
    // The rod reaches max_depth: the last row is within one sample of it.
    const auto last_line = text.substr(text.rfind('\n', text.size() - 2) + 1);
    const double last_depth = std::stod(last_line.substr(last_line.find(',') + 1));
    EXPECT_NEAR(last_depth, 0.004, 2e-4);
    EXPECT_EQ(text, slurp(b / r["force_csv"].get<std::string>()));
  }
  EXPECT_EQ(slurp(a / "summary.json"), slurp(b / "summary.json"));
  // Every other output too (in-situ statistics, the analysis), but the files holding wall times.
  int compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), a);
    const std::string name = rel.filename().string();
    if (name == "run.json" || name == "bed.json") continue;
    SCOPED_TRACE(rel.string());
    ASSERT_TRUE(fs::exists(b / rel));
    EXPECT_EQ(slurp(entry.path()), slurp(b / rel));
    ++compared;
  }
  EXPECT_GE(compared, 10);
  EXPECT_TRUE(fs::exists(a / "analysis" / "summary.json"));
  EXPECT_TRUE(fs::exists(a / "v1.000" / "statistics.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

// Resume: a study cut short (a speed and the summary missing) is finished from the saved bed,
// with the same bytes as the uninterrupted run; a damaged or foreign checkpoint is refused.
TEST(RunEndToEnd, ResumeFinishesFromTheSavedBedWithTheSameBytes) {
  const fs::path full = fs::temp_directory_path() / "intrude_e2e_full";
  const fs::path cut = fs::temp_directory_path() / "intrude_e2e_cut";
  ASSERT_EQ(run("--out " + full.string()), 0);
  fs::remove_all(cut);
  fs::copy(full, cut, fs::copy_options::recursive);
  fs::remove_all(cut / "v2.000");
  fs::remove(cut / "summary.json");
  const std::string resume = std::string(INTRUDE_EXECUTABLE) + " run " + INTRUDE_TEST_DATA_DIR +
                             "/tiny_run.toml --quiet --resume --out ";
  ASSERT_EQ(std::system((resume + cut.string() + " >/dev/null 2>&1").c_str()), 0);
  for (const char* f : {"summary.json", "v1.000/force.csv", "v2.000/force.csv", "bed.checkpoint"}) {
    EXPECT_EQ(slurp(full / f), slurp(cut / f)) << f;
  }
  // One byte flipped in the checkpoint: exit 2, naming the file.
  {
    std::fstream f(cut / "bed.checkpoint", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4000);
    f.put('\x7f');
  }
  fs::remove(cut / "summary.json");
  const std::string err = (fs::temp_directory_path() / "intrude_e2e_err").string();
  int status = std::system((resume + cut.string() + " 2>" + err).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(slurp(err).find("bed.checkpoint"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(cut / "summary.json"));
  // Another scenario's bed: refused.
  status = std::system((resume + full.string() + " --set grains.density=2500 2>" + err).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(slurp(err).find("different scenario"), std::string::npos) << slurp(err);
  fs::remove_all(full);
  fs::remove_all(cut);
}

}  // namespace

namespace {

// Realizations: each speed runs twice from the one bed, the second shifted half the box and
// stopped at its own depth; the analysis averages them and says how many it had.
TEST(RunEndToEnd, RealizationsRunFromTheShiftedBed) {
  const fs::path dir = fs::temp_directory_path() / "intrude_e2e_realizations";
  ASSERT_EQ(run("--out " + dir.string() + " --set intruder.realizations=2 --set intruder.realization_depth=0.002"), 0);
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  ASSERT_EQ(summary["runs"].size(), 4u);
  EXPECT_EQ(summary["runs"][1]["dir"], "v1.000_r1");
  EXPECT_EQ(summary["runs"][1]["realization"], 1);
  const auto second = nlohmann::json::parse(slurp(dir / "v1.000_r1" / "run.json"));
  EXPECT_EQ(second["max_depth_m"], 0.002);
  EXPECT_DOUBLE_EQ(second["bed_offset_m"][0].get<double>(), 0.01);  // half of the 2 cm box
  // Other grains under the rod: another force curve from the same bed.
  EXPECT_NE(slurp(dir / "v1.000" / "force.csv").substr(0, 2000), slurp(dir / "v1.000_r1" / "force.csv").substr(0, 2000));
  const auto analysis = nlohmann::json::parse(slurp(dir / "analysis" / "summary.json"));
  ASSERT_EQ(analysis["speeds"].size(), 2u);
  EXPECT_EQ(analysis["speeds"][0]["realizations"], 2);
  fs::remove_all(dir);
}

}  // namespace
