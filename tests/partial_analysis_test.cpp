// `intrude analyze` on a study with tasks still missing (issue 27): a synthetic study of two
// realizations per speed, analysed complete and with some runs removed. The missing tasks are
// listed, every number that needs one of them is null and pending, every other number is the
// complete analysis's, and runs from other beds or builds are refused before anything is
// written (docs/analysis-files.md, "Partial studies" and "Mixing").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "app/study_tasks.hpp"
#include "run_executable.hpp"
#include "synthetic_study.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::Outcome;

Outcome intrude(const std::string& args) { return test::run_intrude(args); }

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

json read_json(const fs::path& path) { return json::parse(slurp(path)); }

json analyse(const fs::path& dir) {
  const Outcome o = intrude("analyze " + dir.string());
  EXPECT_EQ(o.exit_code, 0) << o.err;
  return read_json(dir / "analysis" / "summary.json");
}

// Two realizations of each of 0.3, 0.6, 1.0 and 1.6 m/s with statistics: task K is
// speed K / 2, realization K % 2.
test::SyntheticStudy two_realizations() {
  test::SyntheticStudy o;
  o.realizations = 2;
  o.statistics = true;
  return o;
}

void drop_task(const fs::path& dir, const std::string& run) { fs::remove(dir / run / "run.json"); }

// The paths of every pending marker in an analysis summary.
void pending_marks(const json& j, const std::string& at, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      if (key == "pending" || key.ends_with("_pending")) out.push_back(at + "/" + key);
      pending_marks(value, at + "/" + key, out);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) pending_marks(j[i], at + "/" + std::to_string(i), out);
  }
}

const json& by_speed(const json& list, double v0) {
  for (const json& e : list) {
    if (e.contains("v0_m_s") && e["v0_m_s"].get<double>() == v0) return e;
  }
  static const json none;
  ADD_FAILURE() << "no entry for v0 = " << v0;
  return none;
}

// A table row by its quantity (and speed, for the per-speed crossovers).
std::string row_key(const json& row) {
  return row["quantity"].get<std::string>() + (row.contains("v0_m_s") ? fmt::format("@{:g}", row["v0_m_s"].get<double>()) : "");
}

// Every row of the complete table is in the partial one: pending (null) if its key is in
// `pending`, else the same row.
void expect_table(const json& partial, const json& complete, const std::set<std::string>& pending) {
  ASSERT_EQ(partial["table"].size(), complete["table"].size());
  std::set<std::string> seen;
  for (std::size_t i = 0; i < complete["table"].size(); ++i) {
    const json& want = complete["table"][i];
    const json& got = partial["table"][i];
    const std::string key = row_key(want);
    SCOPED_TRACE(key);
    ASSERT_EQ(row_key(got), key);
    seen.insert(key);
    if (pending.count(key)) {
      EXPECT_TRUE(got["ours"].is_null());
      EXPECT_TRUE(got["pass"].is_null());
      EXPECT_EQ(got.value("pending", false), true);
    } else {
      EXPECT_EQ(got, want);
    }
  }
  for (const std::string& key : pending) EXPECT_TRUE(seen.count(key)) << key;
}

// Lines of a CSV file, the header first.
std::vector<std::string> lines_of(const fs::path& path) {
  std::istringstream in(slurp(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> without_prefix(const std::vector<std::string>& lines, const std::string& prefix) {
  std::vector<std::string> kept;
  for (const std::string& l : lines) {
    if (l.rfind(prefix, 0) != 0) kept.push_back(l);
  }
  return kept;
}

TEST(PartialAnalysis, CompleteStudyListsNoMissingTaskAndNothingPending) {
  const json s = analyse(test::synthetic_study("intrude_partial_complete", two_realizations()));
  EXPECT_EQ(s["missing_tasks"], json::array());
  std::vector<std::string> marks;
  pending_marks(s, "", marks);
  EXPECT_TRUE(marks.empty()) << marks.front();
  // The study determines every fit the partial tests below expect to pend.
  EXPECT_TRUE(s["alpha"]["value"].is_number());
  EXPECT_TRUE(s["peak_law"]["exponent"].is_number());
  EXPECT_TRUE(s["crossover_t_tilde"]["value"].is_number());
  EXPECT_TRUE(s["moving_mass_slope"]["value"].is_number());
  EXPECT_EQ(s["flow"].size(), 4u);
}

// Task 5 is 1.0 m/s, realization 1: its speed and what pools the speeds wait; alpha (0.3 m/s)
// and the flow findings (first realizations only) do not.
TEST(PartialAnalysis, MissingRealizationPendsItsSpeedAndTheFitsOverIt) {
  const fs::path ref = test::synthetic_study("intrude_partial_ref_realization", two_realizations());
  const json complete = analyse(ref);
  const fs::path dir = test::synthetic_study("intrude_partial_realization", two_realizations());
  drop_task(dir, "v1.000_r1");
  const json s = analyse(dir);
  EXPECT_EQ(s["missing_tasks"], json::array({5}));

  const json& pending_speed = by_speed(s["speeds"], 1.0);
  EXPECT_EQ(pending_speed.value("pending", false), true);
  for (const char* key : {"peak_force_N", "peak_depth_m", "crossover_t_tilde", "alpha_late", "max_t_tilde"}) {
    EXPECT_TRUE(pending_speed[key].is_null()) << key;
  }
  for (double v0 : {0.3, 0.6, 1.6}) EXPECT_EQ(by_speed(s["speeds"], v0), by_speed(complete["speeds"], v0)) << v0;
  EXPECT_EQ(s["alpha"], complete["alpha"]);
  EXPECT_EQ(s["peak_law"].value("pending", false), true);
  EXPECT_TRUE(s["peak_law"]["exponent"].is_null());
  EXPECT_EQ(s["crossover_t_tilde"].value("pending", false), true);
  EXPECT_TRUE(s["crossover_t_tilde"]["value"].is_null());
  EXPECT_EQ(s["moving_mass_slope"].value("pending", false), true);
  EXPECT_TRUE(s["moving_mass_slope"]["value"].is_null());
  EXPECT_TRUE(s["moving_mass_max_kg"].is_null());
  EXPECT_EQ(s.value("moving_mass_max_kg_pending", false), true);
  EXPECT_EQ(s["flow"], complete["flow"]);
  expect_table(s, complete, {"peak_exponent", "crossover_t_tilde", "crossover_t_tilde_speed@1", "moving_mass_slope"});

  // The mean curves of the complete speeds only, each as the complete study's.
  EXPECT_EQ(lines_of(dir / "analysis" / "force_curves.csv"), without_prefix(lines_of(ref / "analysis" / "force_curves.csv"), "1,"));
  // The done realization's statistics, without a mean force while its speed waits.
  const std::vector<std::string> stats = lines_of(dir / "analysis" / "statistics.csv");
  int rows_of_done_run = 0;
  for (const std::string& line : stats) {
    EXPECT_NE(line.rfind("1,1,", 0), 0u) << "a row of the missing run: " << line;
    if (line.rfind("1,0,", 0) == 0) {
      ++rows_of_done_run;
      EXPECT_TRUE(line.ends_with(",nan")) << line;
    }
  }
  EXPECT_GT(rows_of_done_run, 0);
  EXPECT_EQ(without_prefix(stats, "1,"), without_prefix(lines_of(ref / "analysis" / "statistics.csv"), "1,"));
}

// Task 0 is 0.3 m/s, realization 0: alpha's speed, so every crossover and quasi-static part
// waits; the peaks and the dilation's collapse (speeds at 2 v_c = 0.4 m/s or more) do not.
TEST(PartialAnalysis, MissingSlowestSpeedPendsAlphaAndWhatNeedsIt) {
  const json complete = analyse(test::synthetic_study("intrude_partial_ref_slowest", two_realizations()));
  const fs::path dir = test::synthetic_study("intrude_partial_slowest", two_realizations());
  drop_task(dir, "v0.300");
  const json s = analyse(dir);
  EXPECT_EQ(s["missing_tasks"], json::array({0}));
  EXPECT_EQ(s["alpha"].value("pending", false), true);
  EXPECT_TRUE(s["alpha"]["value"].is_null());
  EXPECT_EQ(s["alpha"]["speed_m_s"], 0.3);
  EXPECT_EQ(by_speed(s["speeds"], 0.3).value("pending", false), true);
  for (double v0 : {0.6, 1.0, 1.6}) {
    SCOPED_TRACE(v0);
    const json& got = by_speed(s["speeds"], v0);
    const json& want = by_speed(complete["speeds"], v0);
    for (const char* key : {"peak_force_N", "peak_force_uncertainty_N", "peak_depth_m", "alpha_late", "max_t_tilde", "realizations"}) {
      EXPECT_EQ(got[key], want[key]) << key;
    }
    for (const char* key : {"crossover_t_tilde", "peak_quasi_static_N", "first_reach_t_tilde"}) {
      EXPECT_TRUE(got[key].is_null()) << key;
      EXPECT_EQ(got.value(std::string(key) + "_pending", false), true) << key;
    }
    EXPECT_FALSE(got.contains("pending"));
    EXPECT_EQ(by_speed(s["flow"], v0), by_speed(complete["flow"], v0));
  }
  EXPECT_EQ(s["peak_law"].value("pending", false), true);
  EXPECT_EQ(by_speed(s["flow"], 0.3).value("pending", false), true);
  expect_table(s, complete,
               {"alpha", "peak_exponent", "crossover_t_tilde", "crossover_t_tilde_speed@0.3", "crossover_t_tilde_speed@0.6",
                "crossover_t_tilde_speed@1", "crossover_t_tilde_speed@1.6", "moving_mass_slope", "annulus_dilation",
                "strip_sign_change", "fast_momentum_peak", "mean_momentum_exponent"});
}

// The peak law uses the speeds from peak_fit_min_speed (0.4 m/s) up, and alpha (0.25 m/s): a
// missing run at 0.3 m/s leaves it as it is.
TEST(PartialAnalysis, FitWaitsOnlyForItsOwnRuns) {
  test::SyntheticStudy o = two_realizations();
  o.speeds = {0.25, 0.3, 0.6, 1.0, 1.6};
  const json complete = analyse(test::synthetic_study("intrude_partial_ref_own", o));
  const fs::path dir = test::synthetic_study("intrude_partial_own", o);
  drop_task(dir, "v0.300_r1");
  const json s = analyse(dir);
  EXPECT_EQ(s["missing_tasks"], json::array({3}));
  EXPECT_EQ(s["alpha"], complete["alpha"]);
  EXPECT_EQ(s["peak_law"], complete["peak_law"]);
  EXPECT_TRUE(s["peak_law"]["exponent"].is_number());
  expect_table(s, complete, {"crossover_t_tilde", "crossover_t_tilde_speed@0.3", "moving_mass_slope"});
}

TEST(PartialAnalysis, NoTaskDoneIsAllPendingAndExitsZero) {
  const fs::path dir = test::synthetic_study("intrude_partial_none", two_realizations());
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory()) fs::remove(entry.path() / "run.json");
  }
  const json s = analyse(dir);
  EXPECT_EQ(s["missing_tasks"], json::array({0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(s["alpha"].value("pending", false), true);
  ASSERT_EQ(s["speeds"].size(), 4u);
  for (const json& speed : s["speeds"]) EXPECT_EQ(speed.value("pending", false), true);
  for (const json& row : s["table"]) {
    if (row["quantity"] == "phi0") continue;  // the bed's, known before any run
    EXPECT_EQ(row.value("pending", false), true) << row_key(row);
    EXPECT_TRUE(row["ours"].is_null()) << row_key(row);
  }
}

TEST(PartialAnalysis, ReportShowsPendingNumbersAndTheMissingTasks) {
  const fs::path dir = test::synthetic_study("intrude_partial_report", two_realizations());
  drop_task(dir, "v0.300");
  drop_task(dir, "v1.600_r1");
  analyse(dir);
  const Outcome o = intrude("report " + dir.string() + " --quiet");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::string html = slurp(dir / "report" / "index.html");
  EXPECT_NE(html.find("id=\"missing-tasks\""), std::string::npos);
  EXPECT_NE(html.find("0, 7"), std::string::npos);
  EXPECT_NE(html.find(">pending</span>"), std::string::npos);
}

// --- Mixing: one bed and one build per study folder.

void set_key(const fs::path& file, const std::string& key, const json& value) {
  json j = read_json(file);
  if (value.is_null()) {
    j.erase(key);
  } else {
    j[key] = value;
  }
  test::write(file, j.dump(2) + "\n");
}

// Refused with exit 2, one line naming the run and the value; the analysis a folder had stays.
void expect_refused(const fs::path& dir, const std::string& names, const std::string& value) {
  const bool had = fs::exists(dir / "analysis" / "summary.json");
  const std::string before = had ? slurp(dir / "analysis" / "summary.json") : "";
  const Outcome o = intrude("analyze " + dir.string());
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find(names), std::string::npos) << o.err;
  EXPECT_NE(o.err.find(value), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  if (had) {
    EXPECT_EQ(slurp(dir / "analysis" / "summary.json"), before);
  } else {
    EXPECT_FALSE(fs::exists(dir / "analysis"));
  }
}

TEST(PartialAnalysis, AnotherBedIsRefused) {
  const fs::path dir = test::synthetic_study("intrude_mix_bed", two_realizations());
  set_key(dir / "v1.000_r1" / "run.json", "bed_checksum", "00000000000000bb");
  expect_refused(dir, "v1.000_r1/run.json", "00000000000000bb");
  const Outcome o = intrude("analyze " + dir.string());
  EXPECT_NE(o.err.find("00000000000000aa"), std::string::npos) << "names what is allowed: " << o.err;
  // A refusal leaves an analysis already there alone.
  set_key(dir / "v1.000_r1" / "run.json", "bed_checksum", "00000000000000aa");
  analyse(dir);
  set_key(dir / "v0.600" / "run.json", "bed_checksum", "00000000000000cc");
  expect_refused(dir, "v0.600/run.json", "00000000000000cc");
}

TEST(PartialAnalysis, RunsWithAndWithoutABedChecksumAreRefusedUnlessTaskJsonNamesIt) {
  const fs::path dir = test::synthetic_study("intrude_mix_unrecorded", two_realizations());
  set_key(dir / "v0.600_r1" / "run.json", "bed_checksum", nullptr);
  expect_refused(dir, "v0.600_r1/run.json", "(none)");
  // A campaign script's task.json records the bed for a build that predates the key.
  test::write(dir / "v0.600_r1" / "task.json", json{{"commit", "0123456789ab"}, {"bed_checksum", "00000000000000aa"}}.dump());
  analyse(dir);
  test::write(dir / "v0.600_r1" / "task.json", json{{"commit", "0123456789ab"}, {"bed_checksum", "00000000000000dd"}}.dump());
  expect_refused(dir, "v0.600_r1/task.json", "00000000000000dd");
}

TEST(PartialAnalysis, AnotherBuildIsRefusedUnlessTheCampaignListsIt) {
  const fs::path dir = test::synthetic_study("intrude_mix_commit", two_realizations());
  set_key(dir / "v1.600" / "run.json", "commit", "fedcba987654");
  expect_refused(dir, "v1.600/run.json", "fedcba987654");
  test::write(dir / "campaign.json", json{{"commit", "0123456789ab"}}.dump());
  expect_refused(dir, "v1.600/run.json", "fedcba987654");
  // Full hashes against the runs' 12-digit ones: compared on the shorter length.
  test::write(dir / "campaign.json", json{{"commit", "0123456789abcdef0123456789abcdef01234567"},
                                          {"same_bytes_as", {"fedcba9876543210fedcba9876543210fedcba98"}}}.dump());
  const json s = analyse(dir);
  EXPECT_EQ(s["missing_tasks"], json::array());
  // A dirty build is another build, unless listed as it is.
  set_key(dir / "v1.600" / "run.json", "commit", "fedcba987654-dirty");
  expect_refused(dir, "v1.600/run.json", "fedcba987654-dirty");
  test::write(dir / "campaign.json", json{{"commit", "0123456789ab"}, {"same_bytes_as", {"fedcba987654-dirty"}}}.dump());
  analyse(dir);
}

// Folders from before bed_checksum (docs/results/ holds some) are analysed as they were.
TEST(PartialAnalysis, FoldersFromBeforeTheBedChecksumAreNotChecked) {
  test::SyntheticStudy o = two_realizations();
  o.bed_checksum = "";
  const fs::path dir = test::synthetic_study("intrude_mix_legacy", o);
  set_key(dir / "v1.600" / "run.json", "commit", "fedcba987654");
  set_key(dir / "v0.300" / "run.json", "commit", nullptr);
  EXPECT_EQ(analyse(dir)["missing_tasks"], json::array());
  // campaign.json is a promise about builds even there.
  test::write(dir / "campaign.json", json{{"commit", "0123456789ab"}}.dump());
  expect_refused(dir, "v0.300/run.json", "(none)");
}

TEST(PartialAnalysis, CommitsCompareOnTheShorterPrefixAndDirtyIsAnotherBuild) {
  EXPECT_TRUE(same_commit("0123456789ab", "0123456789abcdef"));
  EXPECT_TRUE(same_commit("0123456789abcdef", "0123456789ab"));
  EXPECT_TRUE(same_commit("0123456789ab-dirty", "0123456789ab-dirty"));
  EXPECT_TRUE(same_commit("0123456789ab-dirty", "0123456789abcdef-dirty"));
  EXPECT_FALSE(same_commit("0123456789ab", "0123456789ab-dirty"));
  EXPECT_FALSE(same_commit("0123456789ab", "0123456789ac"));
  EXPECT_FALSE(same_commit("0123456789ab", ""));
  EXPECT_FALSE(same_commit("012345", "0123456789ab"));  // too short to stand for a commit
  EXPECT_FALSE(same_commit("unknown", "unknown-dirty"));
  EXPECT_TRUE(same_commit("unknown", "unknown"));
}

// --- A dynamic study: the done runs are analysed, the others listed.

std::string penetration_csv(double v0, double deceleration_m_s2, double mass_kg) {
  std::string out = "time_s,depth_m,speed_m_s,force_z_N,contacts\n";
  for (double t = 0.0; t <= v0 / deceleration_m_s2 + 1e-12; t += 1e-4) {
    const double v = v0 - deceleration_m_s2 * t;
    out += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},5\n", t, v0 * t - 0.5 * deceleration_m_s2 * t * t, v,
                       mass_kg * (deceleration_m_s2 + 9.81));
  }
  return out;
}

fs::path free_flight_study(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  json runs = json::array();
  for (double v0 : {1.0, 2.0}) {
    const std::string run = fmt::format("v{:.3f}", v0);
    const double deceleration = 40.0, mass = 0.05;
    const double stop = v0 / deceleration;
    test::write(dir / run / "force.csv", penetration_csv(v0, deceleration, mass));
    test::write(dir / run / "run.json",
                json{{"v0_m_s", v0}, {"intruder_mass_kg", mass}, {"gravity_m_s2", 9.81}, {"surface_z_m", 0.1},
                     {"start_tip_z_m", 0.1}, {"final_depth_m", 0.5 * v0 * stop}, {"stopped", true}, {"stop_time_s", stop},
                     {"start_time_s", 0.0}, {"load_N", 0.0}, {"commit", "0123456789ab"}, {"bed_checksum", "00000000000000aa"}}
                    .dump(2));
    runs.push_back({{"v0_m_s", v0}, {"load_N", 0.0}, {"realization", 0}, {"dir", run}, {"force_csv", run + "/force.csv"}});
  }
  test::write(dir / "summary.json", json{{"mode", "free-flight"}, {"phi0", 0.6},
                                         {"analysis_settings", settings_json(test::synthetic_settings())}, {"runs", runs}}
                                        .dump(2));
  return dir;
}

TEST(PartialAnalysis, DynamicStudyAnalysesTheDoneRunsAndListsTheOthers) {
  const fs::path ref = free_flight_study("intrude_partial_free_flight_ref");
  const json complete = analyse(ref);
  EXPECT_EQ(complete["missing_tasks"], json::array());
  std::vector<std::string> marks;
  pending_marks(complete, "", marks);
  EXPECT_TRUE(marks.empty());
  const fs::path dir = free_flight_study("intrude_partial_free_flight");
  drop_task(dir, "v2.000");
  const json s = analyse(dir);
  EXPECT_EQ(s["missing_tasks"], json::array({1}));
  ASSERT_EQ(s["runs"].size(), 2u);
  EXPECT_EQ(s["runs"][0], complete["runs"][0]);
  EXPECT_EQ(s["runs"][1].value("pending", false), true);
  EXPECT_TRUE(s["runs"][1]["final_depth_m"].is_null());
  EXPECT_EQ(s["uehara_slope"].value("pending", false), true);
  EXPECT_EQ(lines_of(dir / "analysis" / "penetration.csv").size(), 2u);  // the header and the done run
}

}  // namespace
}  // namespace intrude
