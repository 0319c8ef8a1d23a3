// Instability guards (issue 5): a time step 10x above the safe one, a stiffness lowered 1000x and
// a NaN injected into a velocity each stop tiny_run's lattice pour with exit code 1 and one line
// naming the step, the time, a grain and what to change; the last good checkpoint stays, whole.
// A NaN injected while it rains stops the rain the same way.
#include <gtest/gtest.h>

#include <regex>

#include "contact/hertz_history.hpp"
#include "io/run_checkpoint.hpp"
#include "kill_test_support.hpp"

namespace {

using namespace intrude_test;

struct Stopped {
  Finished run;
  fs::path dir;
};

Stopped run_unstable(const std::string& name, std::vector<std::string> sets, bool rain = false) {
  const fs::path dir = fs::temp_directory_path() / ("intrude_unstable_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::vector<std::string> args{"--out", dir.string(), "--set", "run.checkpoint_interval=0.001"};
  if (!rain) {
    args.push_back("--set");
    args.push_back("preparation.method=\"lattice\"");
  }
  for (auto& s : sets) { args.push_back("--set"); args.push_back(s); }
  return {run_intrude(args, dir.string() + ".err"), dir};
}

void expect_stopped(const Stopped& s, const std::string& hint_key, const std::string& step_key = "run.timestep") {
  EXPECT_EQ(s.run.exit_code, 1) << s.run.err;
  EXPECT_EQ(std::count(s.run.err.begin(), s.run.err.end(), '\n'), 1) << s.run.err;
  EXPECT_TRUE(std::regex_search(s.run.err, std::regex(R"(unstable at step [0-9]+ \(t = [0-9.e-]+ s\): .*grains? [0-9]+)")))
      << s.run.err;
  EXPECT_NE(s.run.err.find("hint: reduce " + step_key + " (now "), std::string::npos) << s.run.err;
  EXPECT_NE(s.run.err.find("t_c/10 = "), std::string::npos) << s.run.err;
  EXPECT_NE(s.run.err.find(hint_key), std::string::npos) << s.run.err;
  // The last good checkpoint is kept and reads back.
  const fs::path kept = s.dir / "prepare.checkpoint";
  ASSERT_TRUE(fs::exists(kept)) << s.run.err;
  EXPECT_NO_THROW(intrude::read_run_checkpoint<intrude::HertzHistoryLaw::History>(kept.string()));
  EXPECT_FALSE(fs::exists(s.dir / "bed.checkpoint"));
  fs::remove_all(s.dir);
  fs::remove(s.dir.string() + ".err");
}

TEST(Instability, TimeStepTenTimesTheSafeOneStops) {
  // The parser names the safe step when it refuses one.
  const Stopped refused = run_unstable("refused", {"run.timestep=1"});
  ASSERT_EQ(refused.run.exit_code, 2);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(refused.run.err, m, std::regex(R"(t_c/10 = ([0-9.e+-]+) s)"))) << refused.run.err;
  const double safe = std::stod(m[1]);
  const Stopped s = run_unstable("timestep", {"run.allow_unsafe_timestep=true", "run.timestep=" + std::to_string(10.0 * safe)});
  expect_stopped(s, "contact.kn (now 1e+09 Pa)");
}

TEST(Instability, StiffnessLoweredThousandfoldStops) {
  expect_stopped(run_unstable("stiffness", {"contact.kn=1e6"}), "raise contact.kn (now 1e+06 Pa)");
}

TEST(Instability, NanInAVelocityStopsWithinOneStep) {
  const Stopped s = run_unstable("nan", {"run.inject_nan_at_step=2000"});
  EXPECT_NE(s.run.err.find("unstable at step 2001 "), std::string::npos) << s.run.err;
  EXPECT_NE(s.run.err.find("grain 0 has a non-finite position or velocity"), std::string::npos) << s.run.err;
  expect_stopped(s, "contact.kn");
}

TEST(Instability, NanInAVelocityWhileRainingStopsWithinOneStep) {
  // Past the first chunks of the deposit (a batch period each), so that a checkpoint exists.
  const Stopped s = run_unstable("nan_rain", {"run.inject_nan_at_step=1200"}, true);
  EXPECT_NE(s.run.err.find("unstable at step 1201 "), std::string::npos) << s.run.err;
  EXPECT_NE(s.run.err.find("grain 0 has a non-finite position or velocity"), std::string::npos) << s.run.err;
  expect_stopped(s, "preparation.stiffness_factor", "preparation.timestep");
}

TEST(Instability, OverlapLimitIsAKeyWithARange) {
  const Stopped s = run_unstable("overlap_key", {"run.max_overlap=0.9"});
  EXPECT_EQ(s.run.exit_code, 2);
  EXPECT_NE(s.run.err.find("run.max_overlap"), std::string::npos) << s.run.err;
  fs::remove_all(s.dir);
}

}  // namespace
