// A study as a list of tasks (issue 27, CONTRACTS.md "Studies in tasks"): `run --list`, the
// record each task leaves (speed_index, bed_checksum), the per-speed time step, and the promise
// that a study run whole and the same study run as separate tasks, merged, analyse to the
// same bytes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "run_executable.hpp"

namespace {

namespace fs = std::filesystem;
using intrude::test::run_intrude;

const std::string kTiny = std::string(INTRUDE_TEST_DATA_DIR) + "/tiny_run.toml";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<std::map<std::string, std::string>> csv_rows(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream cs(s);
    while (std::getline(cs, cell, ',')) cells.push_back(cell);
    if (!s.empty() && s.back() == ',') cells.emplace_back();
    return cells;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = i < cells.size() ? cells[i] : "";
    rows.push_back(row);
  }
  return rows;
}

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

TEST(StudyTasks, ListGivesEveryPlannedRunWithItsCostThenThePreparationAndTheTotal) {
  const fs::path out = fresh("intrude_tasks_list");
  const auto o = run_intrude("run " + kTiny + " --list --rate 1e6 --out " + out.string() + " --set intruder.realizations=2");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_FALSE(fs::exists(out)) << "--list must write nothing";
  const auto rows = csv_rows(o.out);
  ASSERT_EQ(rows.size(), 6u);  // 2 speeds x 2 realizations, the preparation, the total
  const char* dirs[] = {"v1.000", "v1.000_r1", "v2.000", "v2.000_r1"};
  const double speeds[] = {1.0, 1.0, 2.0, 2.0};
  double grain_steps_sum = 0.0, wall_sum = 0.0;
  long steps_sum = 0;
  for (int k = 0; k < 4; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k)];
    EXPECT_EQ(r.at("index"), std::to_string(k));
    EXPECT_EQ(r.at("dir"), dirs[k]);
    EXPECT_EQ(r.at("realization"), std::to_string(k % 2));
    // The tip starts start_gap (0.5 mm) above the surface and goes 4 mm deep at dt = 1.5 us.
    const long steps = std::stol(r.at("steps"));
    EXPECT_EQ(steps, static_cast<long>(std::ceil((0.0005 + 0.004) / (speeds[k] * 1.5e-6))));
    const double grain_steps = std::stod(r.at("grain_steps"));
    const double n_grains = grain_steps / static_cast<double>(steps);
    EXPECT_GT(n_grains, 100.0);
    EXPECT_NEAR(n_grains, std::round(n_grains), 1e-3 * n_grains);
    EXPECT_NEAR(std::stod(r.at("estimated_wall_s")), grain_steps / 1e6, 1.0);
    steps_sum += steps;
    grain_steps_sum += grain_steps;
    wall_sum += std::stod(r.at("estimated_wall_s"));
  }
  EXPECT_EQ(rows[4].at("index"), "preparation");
  EXPECT_GT(std::stod(rows[4].at("estimated_wall_s")), 0.0);
  EXPECT_EQ(rows[5].at("index"), "total");
  EXPECT_EQ(std::stol(rows[5].at("steps")), steps_sum);
  EXPECT_NEAR(std::stod(rows[5].at("grain_steps")), grain_steps_sum, 1e-3 * grain_steps_sum);
  EXPECT_NEAR(std::stod(rows[5].at("estimated_wall_s")), wall_sum + std::stod(rows[4].at("estimated_wall_s")), 3.0);
}

TEST(StudyTasks, ListRefusesARateThatIsNotPositive) {
  const auto o = run_intrude("run " + kTiny + " --list --rate 0");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("--rate"), std::string::npos) << o.err;
}

TEST(StudyTasks, SlurmArrayIsTheListsTasks) {
  const fs::path out = fresh("intrude_tasks_slurm");
  const std::string sets = " --set intruder.realizations=3";
  const auto list = run_intrude("run " + kTiny + " --list" + sets);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  std::size_t tasks = 0;
  for (const auto& r : csv_rows(list.out)) tasks += r.at("index") != "preparation" && r.at("index") != "total";
  ASSERT_EQ(tasks, 6u);
  const auto slurm = run_intrude("run " + kTiny + " --slurm --out " + out.string() + sets);
  ASSERT_EQ(slurm.exit_code, 0) << slurm.err;
  EXPECT_NE(slurp(out / "slurm-speeds.sh").find("--array=0-" + std::to_string(tasks - 1) + "\n"), std::string::npos)
      << slurp(out / "slurm-speeds.sh");
  fs::remove_all(out);
}

TEST(StudyTasks, PerSpeedTimestepsAreCheckedNamingTheKey) {
  struct Case {
    const char* set;
    const char* says;
  };
  const Case cases[] = {{"'intruder.timesteps=[1e-6]'", "one time step per speed"},
                        {"'intruder.timesteps=[1e-6, -1e-6]'", "intruder.timesteps"},
                        {"'intruder.timesteps=[1e-6, 1e-3]'", "t_c/10"}};
  for (const Case& c : cases) {
    const auto o = run_intrude("run " + kTiny + " --list --set " + c.set);
    EXPECT_EQ(o.exit_code, 2) << c.set;
    EXPECT_NE(o.err.find("intruder.timesteps"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find(c.says), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  }
}

// intruder.timesteps only sets each speed's step: listing run.timestep for every speed gives
// the bytes of the study without the key; another step changes that speed's run alone.
TEST(StudyTasks, PerSpeedTimestepsChangeOnlyTheirSpeedsStep) {
  const fs::path plain = fresh("intrude_tasks_dt_plain"), same = fresh("intrude_tasks_dt_same"), half = fresh("intrude_tasks_dt_half");
  ASSERT_EQ(run_intrude("run " + kTiny + " --quiet --out " + plain.string()).exit_code, 0);
  const auto o_same = run_intrude("run " + kTiny + " --quiet --out " + same.string() + " --set 'intruder.timesteps=[1.5e-6, 1.5e-6]'");
  ASSERT_EQ(o_same.exit_code, 0) << o_same.err;
  const auto o_half = run_intrude("run " + kTiny + " --quiet --out " + half.string() + " --set 'intruder.timesteps=[1.5e-6, 0.75e-6]'");
  ASSERT_EQ(o_half.exit_code, 0) << o_half.err;
  for (const char* run : {"v1.000", "v2.000"}) EXPECT_EQ(slurp(plain / run / "force.csv"), slurp(same / run / "force.csv")) << run;
  EXPECT_EQ(slurp(plain / "bed.checkpoint"), slurp(half / "bed.checkpoint")) << "the bed does not depend on the run's step";
  EXPECT_EQ(slurp(plain / "v1.000" / "force.csv"), slurp(half / "v1.000" / "force.csv"));
  EXPECT_NE(slurp(plain / "v2.000" / "force.csv"), slurp(half / "v2.000" / "force.csv"));
  const nlohmann::json fast_plain = read_json(plain / "v2.000" / "run.json"), fast_half = read_json(half / "v2.000" / "run.json");
  EXPECT_EQ(fast_half["timestep_s"].get<double>(), 0.75e-6);
  const double steps_plain = fast_plain["steps"].get<double>(), steps_half = fast_half["steps"].get<double>();
  EXPECT_NEAR(steps_half / steps_plain, 2.0, 2e-3);
  for (const auto& d : {plain, same, half}) fs::remove_all(d);
}

// The acceptance: a study whole, and again as its tasks in separate folders (each
// raining its own bed), merged, gives the same force.csv and the same analysis, byte for byte.
TEST(StudyTasks, AStudyWholeOrInTasksMergedAnalysesToTheSameBytes) {
  const std::string sets = " --set intruder.realizations=2";
  const fs::path whole = fresh("intrude_tasks_whole"), merged = fresh("intrude_tasks_merged");
  const auto o = run_intrude("run " + kTiny + " --quiet --out " + whole.string() + sets);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const char* dirs[] = {"v1.000", "v1.000_r1", "v2.000", "v2.000_r1"};
  std::string checksum;
  for (int k = 0; k < 4; ++k) {
    const fs::path task = fresh("intrude_tasks_piece_" + std::to_string(k));
    const auto t = run_intrude("run " + kTiny + " --quiet --out " + task.string() + " --speed-index " + std::to_string(k) + sets);
    ASSERT_EQ(t.exit_code, 0) << t.err;
    EXPECT_FALSE(fs::exists(task / "analysis")) << "a lone task is not the whole study";
    const nlohmann::json run = read_json(task / dirs[k] / "run.json");
    EXPECT_EQ(run["speed_index"].get<int>(), k);
    const std::string bed = run["bed_checksum"].get<std::string>();
    EXPECT_EQ(bed.size(), 16u);
    if (k == 0) {
      checksum = bed;
      EXPECT_EQ(read_json(whole / dirs[0] / "run.json")["bed_checksum"].get<std::string>(), bed);
      fs::create_directories(merged);
      for (const char* f : {"bed.json", "summary.json", "preparation.csv"}) fs::copy_file(task / f, merged / f);
      EXPECT_EQ(slurp(task / "summary.json"), slurp(whole / "summary.json")) << "the plan is written with the bed";
    }
    EXPECT_EQ(bed, checksum) << "every task's bed is the same bytes";
    fs::copy(task / dirs[k], merged / dirs[k], fs::copy_options::recursive);
    EXPECT_EQ(slurp(task / dirs[k] / "force.csv"), slurp(whole / dirs[k] / "force.csv")) << dirs[k];
    fs::remove_all(task);
  }
  const auto a = run_intrude("analyze " + merged.string());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  std::size_t compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(whole / "analysis")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), whole);
    EXPECT_EQ(slurp(entry.path()), slurp(merged / rel)) << rel;
    ++compared;
  }
  EXPECT_GT(compared, 3u);
  fs::remove_all(whole);
  fs::remove_all(merged);
}

}  // namespace
