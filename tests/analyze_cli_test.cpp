// `intrude analyze`: a study folder of synthetic force curves with known alpha and crossover is
// analysed end to end; a measured force trace (CSV of depth or time and force) goes through
// the same pipeline; missing or corrupt files exit 2 naming the file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <cstdio>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "protocol/analysis_setup.hpp"
#include "run_executable.hpp"
#include "synthetic_study.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

using intrude::test::Outcome;
Outcome intrude(const std::string& args) { return intrude::test::run_intrude(args); }

using test::synthetic_study;
using test::write;
using test::force_csv;

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(AnalyzeCli, SyntheticStudyFillsTheTable) {
  const fs::path dir = synthetic_study("intrude_analyze_study");
  const Outcome o = intrude("analyze " + dir.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const nlohmann::json s = read_json(dir / "analysis" / "summary.json");
  const double alpha = s["alpha"]["value"].get<double>(), alpha_unc = s["alpha"]["uncertainty"].get<double>();
  EXPECT_NEAR(alpha, 35.0, 3.0 * alpha_unc);
  EXPECT_NEAR(s["crossover_t_tilde"]["value"].get<double>(), 1.0, 3.0 * s["crossover_t_tilde"]["uncertainty"].get<double>());
  EXPECT_NEAR(s["peak_law"]["exponent"].get<double>(), 2.0, 3.0 * s["peak_law"]["exponent_uncertainty"].get<double>());
  // alpha, the peak exponent, the crossover over the speeds and at each of them, phi0, the
  // moving-mass slope, and five findings about the flow.
  ASSERT_EQ(s["table"].size(), 10u + s["speeds"].size());
  const std::set<std::string> from_statistics{"moving_mass_slope", "annulus_dilation", "dilation_collapse", "strip_sign_change",
                                              "fast_momentum_peak", "mean_momentum_exponent"};
  for (const auto& row : s["table"]) {
    SCOPED_TRACE(row["quantity"].get<std::string>());
    if (from_statistics.count(row["quantity"].get<std::string>())) continue;  // no statistics here
    // 2 m/s ends at t~ = 1.1 within the 10 cm: no crossover of its own.
    if (row["quantity"] == "crossover_t_tilde_speed" && row["v0_m_s"].get<double>() > 1.7) continue;
    EXPECT_TRUE(row["ours"].is_number());
    EXPECT_TRUE(row["pass"].is_boolean());
  }
  for (const char* file : {"force_curves.csv", "peak_morphology.csv"}) EXPECT_TRUE(fs::exists(dir / "analysis" / file)) << file;
  // v_c is the paper's definition, sqrt(2 g d).
  EXPECT_NEAR(s["v_c_m_s"].get<double>(), std::sqrt(2.0 * 9.81 * 0.002), 1e-12);
}

TEST(AnalyzeCli, MissingOrCorruptFilesExitTwoNamingTheFile) {
  {
    // A run without its force.csv is a task not done yet (issue 27): listed, not an error
    // (tests/partial_analysis_test.cpp).
    const fs::path dir = synthetic_study("intrude_analyze_missing");
    fs::remove(dir / "v0.600" / "force.csv");
    const Outcome o = intrude("analyze " + dir.string());
    EXPECT_EQ(o.exit_code, 0) << o.err;
    EXPECT_EQ(read_json(dir / "analysis" / "summary.json")["missing_tasks"], nlohmann::json::array({1}));
  }
  {
    const fs::path dir = synthetic_study("intrude_analyze_bad_number");
    std::ofstream(dir / "v1.000" / "force.csv", std::ios::app) << "0.5,0.2,abc\n";
    const Outcome o = intrude("analyze " + dir.string());
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find("v1.000/force.csv"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("force_z_N"), std::string::npos) << o.err;
  }
  {
    const fs::path dir = synthetic_study("intrude_analyze_bad_json");
    write(dir / "summary.json", "{\"runs\": [");
    const Outcome o = intrude("analyze " + dir.string());
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find("summary.json"), std::string::npos) << o.err;
  }
  {
    const fs::path dir = synthetic_study("intrude_analyze_missing_stats");
    nlohmann::json s = read_json(dir / "summary.json");
    s["runs"][0]["statistics_csv"] = "v0.300/statistics.csv";
    write(dir / "summary.json", s.dump());
    const Outcome o = intrude("analyze " + dir.string());
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find("statistics.csv"), std::string::npos) << o.err;
  }
  {
    const fs::path dir = synthetic_study("intrude_analyze_truncated");
    write(dir / "v0.300" / "force.csv", "time_s,depth_m,force_z_N\n0.1,0.01,1.0\n0.2,0.02");
    const Outcome o = intrude("analyze " + dir.string());
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find("v0.300/force.csv"), std::string::npos) << o.err;
  }
  const Outcome none = intrude("analyze /nonexistent/folder");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("/nonexistent/folder"), std::string::npos) << none.err;
  EXPECT_EQ(intrude("report /nonexistent/folder").exit_code, 2);
}

TEST(AnalyzeCli, MeasuredTraceGoesThroughTheSamePipeline) {
  const fs::path dir = fs::temp_directory_path() / "intrude_analyze_trace";
  fs::remove_all(dir);
  test::SyntheticTruth truth;
  const ForceTrace t = test::synthetic_trace(truth, test::synthetic_settings(), 0.5, 99);
  // A sensor's file: depth in m and force in N, with a comment line.
  std::string by_depth = "# rod 2 cm, 0.5 m/s\ndepth_m,force_N\n", by_time = "time_s,force_N\n";
  for (std::size_t i = 0; i < t.depth_m.size(); ++i) {
    by_depth += fmt::format("{:.9g},{:.9g}\n", t.depth_m[i], t.force_N[i]);
    by_time += fmt::format("{:.9g},{:.9g}\n", t.depth_m[i] / 0.5, t.force_N[i]);
  }
  write(dir / "by_depth.csv", by_depth);
  write(dir / "by_time.csv", by_time);
  for (const char* file : {"by_depth.csv", "by_time.csv"}) {
    SCOPED_TRACE(file);
    const fs::path out = dir / (std::string(file) + ".out");
    const Outcome o = intrude(fmt::format("analyze {} --trace {} --speed 0.5 --diameter 0.02 --phi0 0.6", out.string(),
                                          (dir / file).string()));
    ASSERT_EQ(o.exit_code, 0) << o.err;
    const nlohmann::json s = read_json(out / "analysis" / "summary.json");
    EXPECT_EQ(s["inputs"]["source"], "measured trace");
    EXPECT_NEAR(s["alpha"]["value"].get<double>(), truth.alpha, 3.0 * s["alpha"]["uncertainty"].get<double>());
    EXPECT_LT(s["alpha"]["uncertainty"].get<double>(), 2.0);
    const auto& speed = s["speeds"][0];
    EXPECT_NEAR(speed["crossover_t_tilde"].get<double>(), truth.crossover_t_tilde,
                3.0 * speed["crossover_t_tilde_uncertainty"].get<double>());
    EXPECT_TRUE(fs::exists(out / "analysis" / "force_curves.csv"));
  }
  const Outcome no_speed = intrude(fmt::format("analyze {} --trace {} --diameter 0.02", dir.string(), (dir / "by_depth.csv").string()));
  EXPECT_EQ(no_speed.exit_code, 2);
  EXPECT_NE(no_speed.err.find("--speed"), std::string::npos) << no_speed.err;
  write(dir / "bad.csv", "depth_m,force_N\n0.001,1\nx,2\n");
  const Outcome bad = intrude(fmt::format("analyze {} --trace {} --speed 1 --diameter 0.02", dir.string(), (dir / "bad.csv").string()));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.csv"), std::string::npos) << bad.err;
  const Outcome no_force = intrude(fmt::format("analyze {} --trace {} --speed 1 --diameter 0.02", dir.string(), (dir / "by_depth.csv").string() + ".none"));
  EXPECT_EQ(no_force.exit_code, 2);
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

bool is_png(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, 8);
  return in && std::string(head, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

// intrude run ends with the analysis and, when analysis.report is on, the report.
TEST(RunReport, RunWritesAnalysisAndReport) {
  const fs::path out = fs::temp_directory_path() / "intrude_run_report";
  fs::remove_all(out);
  const Outcome o = intrude(std::string("run ") + INTRUDE_TEST_DATA_DIR + "/tiny_run.toml --quiet --out " + out.string() +
                            " --set analysis.report=true --set analysis.sample_depth=2e-4 --set run.snapshot_depths=[0.002]");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* f : {"summary.json", "force_curves.csv", "statistics.csv", "peak_morphology.csv"}) {
    EXPECT_TRUE(fs::exists(out / "analysis" / f)) << f;
  }
  ASSERT_TRUE(fs::exists(out / "report" / "index.html"));
  for (const char* f : {"force_depth.png", "peak_vs_speed.png", "phi_center_edge.png", "momentum.png"}) {
    EXPECT_TRUE(is_png(out / "report" / f)) << f;
  }
  const nlohmann::json s = read_json(out / "analysis" / "summary.json");
  EXPECT_EQ(s["table"].size(), 10u + s["speeds"].size());
  EXPECT_TRUE(s["inputs"]["phi0"].is_number());
  // The saved snapshot is coarse-grained after the fact on the in-situ grid: inside the bed,
  // away from the rod, the packing is the bed's.
  const fs::path field = out / "analysis" / "field_v1.000_depth0.0020.csv";
  ASSERT_TRUE(fs::exists(field));
  std::ifstream in(field);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "r_m,depth_m,phi,v_r_m_s,v_z_m_s,v_theta_m_s,speed_m_s");
  double phi_sum = 0.0;
  int cells = 0;
  while (std::getline(in, line)) {
    double r = 0, depth = 0, phi = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &r, &depth, &phi), 3) << line;
    if (r > 0.006 && r < 0.009 && depth > 0.004 && depth < 0.008) {
      phi_sum += phi;
      ++cells;
    }
  }
  ASSERT_GT(cells, 0);
  // The region holds a few dozen grains of a bed of a few hundred, 2 mm from a rod that has
  // just entered, so its packing scatters by several hundredths from one trajectory to the
  // next (a change in the order of the force sums moved it from inside 0.06 to 0.0604). The
  // check is for the coarse-graining's normalisation (a factor of 2 or a unit error is off by
  // 0.3 or more), so it allows 0.1.
  EXPECT_NEAR(phi_sum / cells, s["inputs"]["phi0"].get<double>(), 0.1);
  std::ifstream index(out / "analysis" / "fields.csv");
  const std::string fields((std::istreambuf_iterator<char>(index)), {});
  EXPECT_NE(fields.find("field_v1.000_depth0.0020.csv"), std::string::npos) << fields;
}

}  // namespace
}  // namespace intrude
